/* hlac.c - the 25 binary HLAC patterns (Otsu, order 0..2, 3x3 window)
 * counted per 8x8 block of a 64x64 image.
 *
 * For a pattern with points (dx1, dy1), (dx2, dy2) besides the centre, the
 * word  row[y] & shifted(row[y+dy1], dx1) & shifted(row[y+dy2], dx2)  has
 * bit x set where (x, y) is the centre of a match. Byte i of that word is
 * block column i, so a per-byte popcount summed over the block's 8 rows
 * gives all 8 blocks of a block row at once (each count <= 64: no carry).
 */
#include "hp_internal.h"

const char *const hp_hlac_masks[HP_HLAC_PATTERNS] = {
    "000010000", "000011000", "001010000", "010010000", "100010000",
    "000111000", "001010100", "010010010", "100010001", "001110000",
    "010010100", "100010010", "000110001", "000011100", "001010010",
    "010010001", "100011000", "010110000", "100010100", "000110010",
    "000010101", "000011010", "001010001", "010011000", "101010000"
};

/* The masks' non-centre points as indices into the 3x3 window, row-major
 * (4 = centre, used as "no point": the centre ANDed again changes nothing).
 * Kept in step with hp_hlac_masks by tests/test_hlac.c. */
static const uint8_t points[HP_HLAC_PATTERNS][2] = {
    {4, 4}, {5, 4}, {2, 4}, {1, 4}, {0, 4},
    {3, 5}, {2, 6}, {1, 7}, {0, 8}, {2, 3},
    {1, 6}, {0, 7}, {3, 8}, {5, 6}, {2, 7},
    {1, 8}, {0, 5}, {1, 3}, {0, 6}, {3, 7},
    {6, 8}, {5, 7}, {2, 8}, {1, 5}, {0, 2}
};

int hp_hlac(const hp_bitmap64 *in, uint8_t out[HP_HLAC_SIZE])
{
    /* sh[p][y]: the row y + dy seen at offset dx, for window point
     * p = (dy + 1) * 3 + (dx + 1); rows outside the image are zero. */
    uint64_t sh[9][HP_SIL_SIZE];
    int y, k, p, by, bx;

    if (!in || !out)
        return HP_ERR_NULL;
    for (p = 0; p < 9; p++) {
        int dy = p / 3 - 1, dx = p % 3 - 1;
        for (y = 0; y < HP_SIL_SIZE; y++) {
            int sy = y + dy;
            uint64_t r = (sy >= 0 && sy < HP_SIL_SIZE) ? in->row[sy] : 0;
            /* bit x must hold pixel x + dx */
            sh[p][y] = dx > 0 ? r >> 1 : dx < 0 ? r << 1 : r;
        }
    }
    for (k = 0; k < HP_HLAC_PATTERNS; k++) {
        const uint64_t *a = sh[points[k][0]], *b = sh[points[k][1]];
        const uint64_t *c = sh[4];
        for (by = 0; by < HP_HLAC_BLOCKS; by++) {
            uint64_t sum = 0;
            for (y = by * 8; y < by * 8 + 8; y++)
                sum += hp_popcount_bytes(c[y] & a[y] & b[y]);
            for (bx = 0; bx < HP_HLAC_BLOCKS; bx++)
                out[(by * HP_HLAC_BLOCKS + bx) * HP_HLAC_PATTERNS + k] = (uint8_t)(sum >> (8 * bx));
        }
    }
    return HP_OK;
}

/* skin_model.c - the operator's skin against their background under their
 * light, learned from the calibration recording (docs/binarize.md).
 *
 * The fixed YCbCr box of hp_binarize knows one skin under one light; a
 * colour cast moves skin out of it and over-exposure bleaches it. Here two
 * histograms are counted from pixels whose class is known (the still flat
 * hand of the calibration, placed by the fitted mount): hand and
 * background, over
 *   - chromaticity, r = 32 R / (R + G + B) and g = 32 G / (R + G + B),
 *     32 x 32 cells: a change of exposure scales R, G and B alike and
 *     leaves it where it was, which CbCr (a difference from luma, scaled
 *     by it) does not;
 *   - three brightness bands, because chromaticity stops meaning colour
 *     at both ends: dark (R + G + B < 96: a few levels of noise swing it
 *     across the table), lit, and clipped (a channel at 248 or more: the
 *     sensor has lost that channel's ratio). Dark and clipped pixels are
 *     thus judged against the recording's own dark and clipped pixels,
 *     never by a chromaticity measured where it meant colour; between
 *     them, one band, so that exposure moves nothing.
 * A cell is hand when its share of the hand's samples exceeds its share of
 * the background's (the likelihood ratio at equal priors); a cell without
 * samples takes its 3 x 3 chromaticity neighbours' together, then (none
 * in its band there either) all bands' neighbours at that chromaticity;
 * one without any is background. The model (384 bytes) is compiled into
 * two 32 x 32 x 32 bit tables (RGB and YUYV, 4 KB each, so the L1 cache
 * keeps them) indexed by the top five bits of each channel: binarization
 * costs one table lookup per pixel (per pair of YUYV pixels).
 * Integer arithmetic throughout.
 */
#include <string.h>

#include "hp_internal.h"

#define CELLS (HP_SKIN_CHROMA * HP_SKIN_CHROMA)
#define DARK_SUM 96   /* R + G + B below: the dark band */
#define CLIP_LEVEL 248 /* a channel at or above: the clipped band (the top cell of a 5-bit channel) */

static int band_of(int r, int g, int b)
{
    int s = r + g + b, mx = r > g ? (r > b ? r : b) : (g > b ? g : b);
    return mx >= CLIP_LEVEL ? 2 : s < DARK_SUM ? 0 : 1;
}

static int cell_of(int r, int g, int b)
{
    int s = r + g + b, cr, cg;
    if (s == 0)
        return 0;
    cr = HP_SKIN_CHROMA * r / s;
    cg = HP_SKIN_CHROMA * g / s;
    if (cr > HP_SKIN_CHROMA - 1)
        cr = HP_SKIN_CHROMA - 1;
    if (cg > HP_SKIN_CHROMA - 1)
        cg = HP_SKIN_CHROMA - 1;
    return cg * HP_SKIN_CHROMA + cr;
}

static uint8_t clamp255(int v)
{
    return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
}

/* BT.601 full-range YCbCr -> RGB (Q16), the inverse of binarize.c's. */
static void ycbcr_to_rgb(int y, int cb, int cr, uint8_t rgb[3])
{
    int u = cb - 128, v = cr - 128;
    rgb[0] = clamp255(y + ((91881 * v + 32768) >> 16));
    rgb[1] = clamp255(y - ((22554 * u + 46802 * v - 32768) >> 16));
    rgb[2] = clamp255(y + ((116130 * u + 32768) >> 16));
}

void hp_skin_counts_clear(hp_skin_counts *c)
{
    if (c)
        memset(c, 0, sizeof *c);
}

/* The centre of pixel x's table cell (the top five bits of each channel,
 * as the lookup indexes it) as RGB: the model sees every pixel so, in the
 * fit and in the table alike. YUYV: the pair's chroma with the pixel's own
 * luma. */
static void cell_rgb(const hp_frame *f, const uint8_t *row, int x, uint8_t rgb[3])
{
    if (f->format == HP_FORMAT_RGB24) {
        const uint8_t *q = row + 3 * (size_t)x;
        rgb[0] = (uint8_t)((q[0] & 0xf8) + 4);
        rgb[1] = (uint8_t)((q[1] & 0xf8) + 4);
        rgb[2] = (uint8_t)((q[2] & 0xf8) + 4);
    } else {
        const uint8_t *q = row + 4 * (size_t)(x / 2);
        ycbcr_to_rgb((q[2 * (x % 2)] & 0xf8) + 4, (q[1] & 0xf8) + 4, (q[3] & 0xf8) + 4, rgb);
    }
}

static int pixel_args(const hp_frame *f, int x, int y)
{
    int st;
    if ((st = hp_frame_check(f)) != HP_OK)
        return st;
    if (f->format == HP_FORMAT_GREY)
        return HP_ERR_FORMAT;
    if (x < 0 || y < 0 || x >= f->width || y >= f->height)
        return HP_ERR_PARAM;
    return HP_OK;
}

int hp_skin_counts_add(hp_skin_counts *c, const hp_frame *f, int x, int y, int hand)
{
    uint8_t rgb[3];
    uint32_t *n;
    int st;
    if (!c || !f)
        return HP_ERR_NULL;
    if ((st = pixel_args(f, x, y)) != HP_OK)
        return st;
    cell_rgb(f, f->data + (size_t)y * (size_t)f->stride, x, rgb);
    n = &c->n[hand ? 1 : 0][band_of(rgb[0], rgb[1], rgb[2])][cell_of(rgb[0], rgb[1], rgb[2])];
    if (*n < UINT32_MAX)
        (*n)++;
    return HP_OK;
}

/* The 3 x 3 chromaticity neighbourhood's sum of band b of class k (64 bits:
 * no overflow whatever the counts). */
static uint64_t smoothed(const hp_skin_counts *c, int k, int b, int cell)
{
    int cr = cell % HP_SKIN_CHROMA, cg = cell / HP_SKIN_CHROMA, dr, dg;
    uint64_t s = 0;
    for (dg = -1; dg <= 1; dg++)
        for (dr = -1; dr <= 1; dr++) {
            int r = cr + dr, g = cg + dg;
            if (r >= 0 && g >= 0 && r < HP_SKIN_CHROMA && g < HP_SKIN_CHROMA)
                s += c->n[k][b][g * HP_SKIN_CHROMA + r];
        }
    return s;
}

/* hand share > background share at equal priors: h / H > g / G (the fit
 * runs once per calibration, not per frame: double is fine) */
static int more_hand(uint64_t h, uint64_t g, uint64_t tot_h, uint64_t tot_g)
{
    return (double)h * (double)tot_g > (double)g * (double)tot_h;
}

int hp_skin_model_fit(hp_skin_model *m, const hp_skin_counts *c, hp_skin_fit *fit)
{
    uint64_t tot[2] = {0, 0}, right[2] = {0, 0};
    int k, b, cell;
    if (!m || !c)
        return HP_ERR_NULL;
    for (k = 0; k < 2; k++)
        for (b = 0; b < HP_SKIN_BANDS; b++)
            for (cell = 0; cell < CELLS; cell++)
                tot[k] += c->n[k][b][cell];
    memset(m, 0, sizeof *m);
    if (fit)
        memset(fit, 0, sizeof *fit);
    if (tot[0] == 0 || tot[1] == 0)
        return HP_ERR_PARAM; /* both classes are needed */
    for (b = 0; b < HP_SKIN_BANDS; b++)
        for (cell = 0; cell < CELLS; cell++) {
            uint64_t h = c->n[1][b][cell], g = c->n[0][b][cell];
            int hand, bb;
            if (h + g == 0) { /* no sample here: its neighbours' */
                h = smoothed(c, 1, b, cell);
                g = smoothed(c, 0, b, cell);
            }
            for (bb = 0; h + g == 0 && bb < HP_SKIN_BANDS; bb++) { /* none in this band: all bands' */
                h += smoothed(c, 1, bb, cell);
                g += smoothed(c, 0, bb, cell);
            }
            hand = h + g > 0 && more_hand(h, g, tot[1], tot[0]);
            if (hand)
                m->hand[b][cell / 64] |= 1ull << (cell % 64);
            right[1] += hand ? c->n[1][b][cell] : 0;
            right[0] += hand ? 0 : c->n[0][b][cell];
        }
    if (fit) {
        fit->hand_samples = tot[1];
        fit->background_samples = tot[0];
        fit->hand_kept_permille = (uint32_t)(right[1] * 1000 / tot[1]);
        fit->background_rejected_permille = (uint32_t)(right[0] * 1000 / tot[0]);
    }
    return HP_OK;
}

static int model_says_hand(const hp_skin_model *m, const uint8_t rgb[3])
{
    int b = band_of(rgb[0], rgb[1], rgb[2]), cell = cell_of(rgb[0], rgb[1], rgb[2]);
    return (int)((m->hand[b][cell / 64] >> (cell % 64)) & 1u);
}

int hp_skin_model_classify(const hp_skin_model *m, const hp_frame *f, int x, int y)
{
    uint8_t rgb[3];
    int st;
    if (!m || !f)
        return HP_ERR_NULL;
    if ((st = pixel_args(f, x, y)) != HP_OK)
        return st;
    cell_rgb(f, f->data + (size_t)y * (size_t)f->stride, x, rgb);
    return model_says_hand(m, rgb);
}

int hp_skin_lut_compile(hp_skin_lut *lut, const hp_skin_model *m)
{
    int i;
    if (!lut || !m)
        return HP_ERR_NULL;
    memset(lut, 0, sizeof *lut);
    /* each cell at its centre: channel values 8 i + 4 of the top five bits */
    for (i = 0; i < HP_SKIN_LUT_CELLS; i++) {
        int a = ((i >> 10) & 31) * 8 + 4, b = ((i >> 5) & 31) * 8 + 4, c = (i & 31) * 8 + 4;
        uint8_t rgb[3];
        rgb[0] = (uint8_t)a; /* RGB24: a = R, b = G, c = B */
        rgb[1] = (uint8_t)b;
        rgb[2] = (uint8_t)c;
        lut->rgb[i >> 5] |= (uint32_t)model_says_hand(m, rgb) << (i & 31);
        ycbcr_to_rgb(c, a, b, rgb); /* YUYV: a = Cb, b = Cr, c = Y */
        lut->yuv[i >> 5] |= (uint32_t)model_says_hand(m, rgb) << (i & 31);
    }
    for (i = 0; i < HP_SKIN_LUT_CELLS / 32; i++) {
        lut->rgb_any[i >> 3] |= (uint8_t)((lut->rgb[i] != 0) << (i & 7));
        lut->yuv_any[i >> 3] |= (uint8_t)((lut->yuv[i] != 0) << (i & 7));
    }
    return HP_OK;
}

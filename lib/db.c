/* db.c - the hand database: header, validation, writing (docs/db-format.md).
 *
 * The database is read-only and used in place: hp_db_open() checks a memory
 * range (a mapped file, a const array in flash) and points into it. Every
 * offset and size is checked against the range before anything past the
 * header is touched, so a damaged file is refused, never read out of bounds.
 */
#include <string.h>

#include "search_kernels.h"

/* A robot section (format 4, docs/db-format.md): a descriptor, then the
 * entries' joints; offsets in it. */
enum {
    ROB_NAME = 0, ROB_JOINTS = 32, ROB_TEXT = 64, ROB_SLOTS = 320, ROB_SLOT = 40,
    SLOT_LOWER = 32, SLOT_UPPER = 34, SLOT_PART = 36,
    ROB_VALUES = ROB_SLOTS + ROB_SLOT * HP_ROBOT_MAX_JOINTS /* 2880, a multiple of 64 */
};

const char *const hp_joint_names[HP_JOINTS] = {
    "thumb_cmc_flex", "thumb_cmc_abd", "thumb_mcp_flex", "thumb_ip_flex",
    "index_mcp_flex", "index_mcp_abd", "index_pip_flex", "index_dip_flex",
    "middle_mcp_flex", "middle_mcp_abd", "middle_pip_flex", "middle_dip_flex",
    "ring_mcp_flex", "ring_mcp_abd", "ring_pip_flex", "ring_dip_flex",
    "little_mcp_flex", "little_mcp_abd", "little_pip_flex", "little_dip_flex"
};

static const uint8_t MAGIC[8] = {'H', 'P', 'D', 'B', '\r', '\n', 0x1a, '\n'};

/* Header field offsets (format version HP_DB_VERSION, docs/db-format.md). */
enum {
    OFF_MAGIC = 0, OFF_VERSION = 8, OFF_HEADER_SIZE = 12, OFF_HEADER_CRC = 16,
    OFF_DATA_CRC = 20, OFF_FILE_SIZE = 24, OFF_COUNT = 32, OFF_JOINTS = 36,
    OFF_FLAGS = 40, OFF_NORM = 44, OFF_RECT = 48, OFF_FRAME_W = 64, OFF_FRAME_H = 68,
    OFF_SIL = 72, OFF_BLOCKS = 76, OFF_PATTERNS = 80, OFF_LAYOUT = 84,
    OFF_C = 88, OFF_C1 = 92, OFF_C2 = 96, OFF_C3 = 100, OFF_C4 = 104,
    OFF_NSECTIONS = 108, OFF_BUILD_ID = 112, OFF_SECTIONS = 128, OFF_PARTS = 320, OFF_ROBOTS = 360,
    OFF_NAMES = 384, OFF_TEXT = 864, OFF_CAMERA = 1888, OFF_CAM_DOUBLES = 1896, OFF_MOUNT = 1968,
    OFF_EDGE = 1992, OFF_END_V2 = 1888, OFF_END_V4 = 1992, OFF_END = 1996
};

#define CAM_DOUBLES (4 + HP_CAMERA_COEFFS) /* fx, fy, cx, cy, k[5] */
#define EDGE_MIN_AREA_MAX (1u << 24)       /* more than any frame's pixels */

enum { SEC_AREA, SEC_TH2, SEC_SIL_BLOCKS, SEC_RIDGE_BLOCKS, SEC_SIL_CELLS, SEC_RIDGE_CELLS, SEC_BLOCK_SUMS,
       SEC_SILHOUETTES, SEC_RIDGES, SEC_HLAC, SEC_JOINTS, SEC_WEIGHTS, NSECTIONS };

#define FEATURE_LAYOUT 1 /* bitmaps row[y] bit x; hlac[(by * 8 + bx) * 25 + k] */

static const uint32_t SEC_ELEM[NSECTIONS] = {
    2, 2, 8, 8, 32, 32, 2 * 3 * 64, 8 * 64, 8 * 64, HP_HLAC_SIZE, 2 * HP_JOINTS, 2
};

typedef char hp_db_header_fits[(OFF_SECTIONS + 16 * NSECTIONS <= OFF_PARTS &&
                                OFF_PARTS + 8 * HP_PARTS <= OFF_NAMES &&
                                OFF_NAMES + HP_JOINTS * HP_DB_NAME_LEN == OFF_TEXT &&
                                OFF_TEXT + HP_DB_TEXT_LEN == OFF_CAMERA &&
                                OFF_CAM_DOUBLES + 8 * CAM_DOUBLES == OFF_MOUNT &&
                                OFF_MOUNT + 3 * 8 == OFF_EDGE && OFF_EDGE + 4 == OFF_END &&
                                OFF_END <= HP_DB_HEADER_SIZE) ? 1 : -1];

typedef char hp_db_robot_fits[(OFF_PARTS + 8 * HP_PARTS <= OFF_ROBOTS && OFF_ROBOTS + 24 <= OFF_NAMES &&
                               ROB_TEXT + HP_ROBOT_TEXT_LEN == ROB_SLOTS && ROB_VALUES % 64 == 0) ? 1 : -1];

static uint64_t align64(uint64_t v) { return (v + HP_DB_ALIGN - 1) & ~(uint64_t)(HP_DB_ALIGN - 1); }

void hp_db_header_default(hp_db_header *h, uint32_t entry_count)
{
    int j;
    if (!h)
        return;
    memset(h, 0, sizeof *h);
    h->version = HP_DB_VERSION;
    h->entry_count = entry_count;
    h->joint_count = HP_JOINTS;
    h->norm_mode = HP_NORM_FIXED;
    h->edge_min_area = HP_CONFIG_EDGE_REGION_AREA;
    h->frame_width = HP_SPEC_WIDTH;
    h->frame_height = HP_SPEC_HEIGHT;
    h->c_q16 = HP_SPEC_C_Q16;
    h->c1_q24 = HP_SPEC_C1_Q24;
    h->c2_q24 = HP_SPEC_C2_Q24;
    h->c3_q8 = HP_SPEC_C3_Q8;
    h->c4_q8 = HP_SPEC_C4_Q8;
    for (j = 0; j < HP_JOINTS; j++)
        strncpy(h->joint_names[j], hp_joint_names[j], HP_DB_NAME_LEN - 1);
    hp_camera_default(&h->camera);
}

void hp_db_spec_camera(hp_camera *c, uint32_t width, uint32_t height)
{
    if (!c)
        return;
    hp_camera_default(c);
    c->width = (int)(width > 100000u ? 0 : width); /* hp_camera_check refuses it */
    c->height = (int)(height > 100000u ? 0 : height);
    c->fx = c->fy = c->width / 2.0; /* HP_SPEC_HFOV_DEG (90) across the width */
    c->cx = (c->width - 1) / 2.0;
    c->cy = (c->height - 1) / 2.0;
}

/* IEEE 754 doubles, little-endian, as the header stores them. */
static double get_f64(const uint8_t *p)
{
    uint64_t u = hp_le64(p);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static void put_f64(uint8_t *p, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    hp_put_le64(p, u);
}

static double *camera_double(hp_camera *c, int i)
{
    double *const f[4] = {&c->fx, &c->fy, &c->cx, &c->cy};
    return i < 4 ? f[i] : &c->k[i - 4];
}

/* The camera and mount a format-3 header records: a camera
 * hp_camera_check accepts, of the frame size the header gives, and a
 * correction hp_mount_rotation accepts. */
static int camera_ok(const hp_db_header *h)
{
    double r[9];
    return hp_camera_check(&h->camera) == HP_OK && (uint32_t)h->camera.width == h->frame_width &&
           (uint32_t)h->camera.height == h->frame_height && hp_mount_rotation(&h->mount, r) == HP_OK;
}

static void read_camera(const uint8_t *p, hp_db_header *h)
{
    int i;
    h->camera.model = (hp_camera_model)hp_le32(p + OFF_CAMERA);
    h->camera.width = (int)h->frame_width;
    h->camera.height = (int)h->frame_height;
    for (i = 0; i < CAM_DOUBLES; i++)
        *camera_double(&h->camera, i) = get_f64(p + OFF_CAM_DOUBLES + 8 * i);
    h->mount.yaw = get_f64(p + OFF_MOUNT);
    h->mount.pitch = get_f64(p + OFF_MOUNT + 8);
    h->mount.roll = get_f64(p + OFF_MOUNT + 16);
}

/* th2 = floor(C1 A^2 + C2 A), saturated to 16 bits. */
static uint16_t th2_of(const hp_db_header *h, uint32_t area)
{
    uint64_t v = ((uint64_t)h->c1_q24 * area * area + (uint64_t)h->c2_q24 * area) >> 24;
    return (uint16_t)(v > 65535u ? 65535u : v);
}

/* Section layout for count entries: offsets and sizes, and the file size. */
static uint64_t layout(uint32_t count, uint64_t off[NSECTIONS], uint64_t len[NSECTIONS])
{
    uint64_t pos = HP_DB_HEADER_SIZE;
    int s;
    for (s = 0; s < NSECTIONS; s++) {
        off[s] = pos;
        len[s] = (uint64_t)count * SEC_ELEM[s];
        pos = align64(pos + len[s]);
    }
    return pos;
}

size_t hp_db_size(uint32_t count)
{
    uint64_t off[NSECTIONS], len[NSECTIONS], total;
    if (count > HP_DB_MAX_ENTRIES)
        return 0;
    total = layout(count, off, len);
    return total > (uint64_t)SIZE_MAX ? 0 : (size_t)total;
}

static int all_zero(const uint8_t *p, size_t n)
{
    while (n--)
        if (*p++)
            return 0;
    return 1;
}

/* A NUL-padded text field: a terminator, and nothing but NULs after it. */
static int text_field_ok(const uint8_t *p, size_t n)
{
    size_t len = 0;
    while (len < n && p[len])
        len++;
    return len < n && all_zero(p + len, n - len);
}

static uint32_t header_crc(const uint8_t *hdr)
{
    static const uint8_t zero[4] = {0, 0, 0, 0};
    uint32_t c = hp_crc32(0, hdr, OFF_HEADER_CRC);
    c = hp_crc32(c, zero, 4);
    return hp_crc32(c, hdr + OFF_HEADER_CRC + 4, HP_DB_HEADER_SIZE - OFF_HEADER_CRC - 4);
}

int hp_db_read_header(const void *data, size_t size, hp_db_header *h)
{
    const uint8_t *p = (const uint8_t *)data;
    uint32_t version;
    int j;

    if (!p || !h)
        return HP_ERR_NULL;
    if (memcmp(p, MAGIC, size < 8 ? size : 8) != 0)
        return HP_ERR_DB_MAGIC;
    if (size < 12)
        return HP_ERR_DB_TRUNCATED;
    version = hp_le32(p + OFF_VERSION);
    if (version > HP_DB_VERSION || version < 2)
        return HP_ERR_DB_VERSION;
    if (size < HP_DB_HEADER_SIZE)
        return HP_ERR_DB_TRUNCATED;
    if (hp_le32(p + OFF_HEADER_SIZE) != HP_DB_HEADER_SIZE || hp_le32(p + OFF_HEADER_CRC) != header_crc(p))
        return HP_ERR_DB_CORRUPT;

    memset(h, 0, sizeof *h);
    h->version = version;
    h->data_crc32 = hp_le32(p + OFF_DATA_CRC);
    h->file_size = hp_le64(p + OFF_FILE_SIZE);
    h->entry_count = hp_le32(p + OFF_COUNT);
    h->joint_count = hp_le32(p + OFF_JOINTS);
    h->norm_mode = hp_le32(p + OFF_NORM);
    h->fixed_rect.x = (int32_t)hp_le32(p + OFF_RECT);
    h->fixed_rect.y = (int32_t)hp_le32(p + OFF_RECT + 4);
    h->fixed_rect.width = (int32_t)hp_le32(p + OFF_RECT + 8);
    h->fixed_rect.height = (int32_t)hp_le32(p + OFF_RECT + 12);
    h->edge_min_area = version >= 5 ? hp_le32(p + OFF_EDGE) : HP_DB_EDGE_MIN_AREA_V4;
    h->frame_width = hp_le32(p + OFF_FRAME_W);
    h->frame_height = hp_le32(p + OFF_FRAME_H);
    h->c_q16 = hp_le32(p + OFF_C);
    h->c1_q24 = hp_le32(p + OFF_C1);
    h->c2_q24 = hp_le32(p + OFF_C2);
    h->c3_q8 = hp_le32(p + OFF_C3);
    h->c4_q8 = hp_le32(p + OFF_C4);
    memcpy(h->build_id, p + OFF_BUILD_ID, 16);
    h->flags = hp_le32(p + OFF_FLAGS);
    for (j = 0; j < HP_PARTS; j++) {
        h->part_blocks[j] = hp_le64(p + OFF_PARTS + 8 * j);
        /* a part table is all there or all absent, as the flag says */
        if (!(h->flags & HP_DB_FLAG_PARTS) != !h->part_blocks[j])
            return HP_ERR_DB_CORRUPT;
    }

    if (h->entry_count > HP_DB_MAX_ENTRIES || h->joint_count != HP_JOINTS ||
        (h->flags & ~(uint32_t)HP_DB_FLAG_PARTS) != 0 || h->norm_mode > HP_NORM_FIXED ||
        hp_le32(p + OFF_SIL) != HP_SIL_SIZE || hp_le32(p + OFF_BLOCKS) != HP_HLAC_BLOCKS ||
        hp_le32(p + OFF_PATTERNS) != HP_HLAC_PATTERNS || hp_le32(p + OFF_LAYOUT) != FEATURE_LAYOUT ||
        hp_le32(p + OFF_NSECTIONS) != NSECTIONS ||
        h->fixed_rect.width < 0 || h->fixed_rect.height < 0 ||
        h->c_q16 > (1u << 24) || h->c1_q24 > (1u << 28) || h->c2_q24 > (1u << 28) ||
        h->c3_q8 > (1u << 24) || h->c4_q8 > (1u << 24) || h->edge_min_area > EDGE_MIN_AREA_MAX ||
        (version < 5 && !all_zero(p + OFF_END_V4, OFF_END - OFF_END_V4)))
        return HP_ERR_DB_CORRUPT;
    if (version >= 4) {
        h->robots_offset = hp_le64(p + OFF_ROBOTS);
        h->robots_size = hp_le64(p + OFF_ROBOTS + 8);
        h->robot_count = hp_le32(p + OFF_ROBOTS + 16);
        if (h->robot_count > HP_DB_MAX_ROBOTS || !h->robot_count != !h->robots_size ||
            !h->robot_count != !h->robots_offset || hp_le32(p + OFF_ROBOTS + 20) != 0)
            return HP_ERR_DB_CORRUPT;
    } else if (!all_zero(p + OFF_ROBOTS, 24)) {
        return HP_ERR_DB_CORRUPT;
    }
    if (!all_zero(p + OFF_SECTIONS + 16 * NSECTIONS, OFF_PARTS - OFF_SECTIONS - 16 * NSECTIONS) ||
        !all_zero(p + OFF_PARTS + 8 * HP_PARTS, OFF_ROBOTS - OFF_PARTS - 8 * HP_PARTS) ||
        !all_zero(p + OFF_ROBOTS + 24, OFF_NAMES - OFF_ROBOTS - 24) ||
        !all_zero(p + OFF_END, HP_DB_HEADER_SIZE - OFF_END))
        return HP_ERR_DB_CORRUPT;
    if (version == 2) { /* before the camera was recorded: rendered for the spec's */
        if (!all_zero(p + OFF_END_V2, OFF_END_V4 - OFF_END_V2))
            return HP_ERR_DB_CORRUPT;
        hp_db_spec_camera(&h->camera, h->frame_width, h->frame_height);
        if (hp_camera_check(&h->camera) != HP_OK)
            return HP_ERR_DB_CORRUPT;
    } else {
        if (hp_le32(p + OFF_CAMERA + 4) != 0)
            return HP_ERR_DB_CORRUPT;
        read_camera(p, h);
        if (!camera_ok(h))
            return HP_ERR_DB_CORRUPT;
    }
    for (j = 0; j < HP_JOINTS; j++) {
        const uint8_t *name = p + OFF_NAMES + j * HP_DB_NAME_LEN;
        if (!text_field_ok(name, HP_DB_NAME_LEN) || strcmp((const char *)name, hp_joint_names[j]) != 0)
            return HP_ERR_DB_CORRUPT;
        memcpy(h->joint_names[j], name, HP_DB_NAME_LEN);
    }
    if (!text_field_ok(p + OFF_TEXT, HP_DB_TEXT_LEN))
        return HP_ERR_DB_CORRUPT;
    memcpy(h->description, p + OFF_TEXT, HP_DB_TEXT_LEN);
    return HP_OK;
}

/* Bit b of the result: block b (8x8 pixels, b = by * 8 + bx) has a pixel. */
static uint64_t block_mask(const uint64_t *rows)
{
    uint64_t m = 0;
    int by, bx;
    for (by = 0; by < 8; by++) {
        uint64_t any = 0;
        int y;
        for (y = 0; y < 8; y++)
            any |= rows[by * 8 + y];
        for (bx = 0; bx < 8; bx++)
            if ((any >> (8 * bx)) & 0xffu)
                m |= 1ull << (by * 8 + bx);
    }
    return m;
}

/* Bit c = cy * 16 + cx of words[c / 64]: cell (cx, cy) of 4x4 pixels has a pixel. */
static void cell_mask(const uint64_t *rows, uint64_t out[4])
{
    int cy, cx;
    out[0] = out[1] = out[2] = out[3] = 0;
    for (cy = 0; cy < 16; cy++) {
        uint64_t any = rows[4 * cy] | rows[4 * cy + 1] | rows[4 * cy + 2] | rows[4 * cy + 3];
        for (cx = 0; cx < 16; cx++)
            if ((any >> (4 * cx)) & 0xfu)
                out[cy / 4] |= 1ull << ((cy % 4) * 16 + cx);
    }
}

static uint32_t popcount_rows(const uint64_t *rows)
{
    uint32_t n = 0;
    int y;
    for (y = 0; y < HP_SIL_SIZE; y++)
        n += (uint32_t)hp_popcount64(rows[y]);
    return n;
}

/* HLAC sums of block b by order: group 0 pattern 0, group 1 patterns 1..4,
 * group 2 patterns 5..24 (hp_hlac_masks). */
static uint16_t block_sum(const uint8_t *hlac, int b, int g)
{
    static const int first[4] = {0, 1, 5, HP_HLAC_PATTERNS};
    uint16_t s = 0;
    int k;
    for (k = first[g]; k < first[g + 1]; k++)
        s = (uint16_t)(s + hlac[b * HP_HLAC_PATTERNS + k]);
    return s;
}

/* Derived sections against the primary data, entry by entry. */
static int derived_ok(const hp_db *db)
{
    uint32_t i;
    int b, k;
    for (i = 0; i < db->count; i++) {
        const uint64_t *sil = db->silhouettes + (size_t)i * HP_SIL_SIZE;
        const uint64_t *ridge = db->ridges + (size_t)i * HP_SIL_SIZE;
        const uint8_t *hl = db->hlac + (size_t)i * HP_HLAC_SIZE;
        uint32_t area = popcount_rows(ridge);
        uint64_t sc[4], rc[4];
        cell_mask(sil, sc);
        cell_mask(ridge, rc);
        if (db->weights[i] == 0 || db->area[i] != area || db->th2[i] != th2_of(&db->header, area) ||
            db->sil_blocks[i] != block_mask(sil) || db->ridge_blocks[i] != block_mask(ridge) ||
            memcmp(db->sil_cells + 4 * (size_t)i, sc, sizeof sc) ||
            memcmp(db->ridge_cells + 4 * (size_t)i, rc, sizeof rc))
            return 0;
        for (k = 0; k < HP_HLAC_SIZE; k++)
            if (hl[k] > 64)
                return 0;
        for (b = 0; b < 64 * 3; b++)
            if (db->block_sums[(size_t)i * 192 + (size_t)b] != block_sum(hl, b / 3, b % 3))
                return 0;
    }
    return 1;
}

/* Bytes of a robot section with joints joints over count entries. */
static uint64_t robot_bytes(uint32_t count, uint32_t joints)
{
    return ROB_VALUES + align64((uint64_t)count * joints * 2);
}

/* A robot descriptor at r (whose size has been checked): a name, 1..64
 * joints, each named with limits in order and a part, nothing else set.
 * Names unique among the joints. */
static int robot_descriptor_ok(const uint8_t *r)
{
    uint32_t n = hp_le32(r + ROB_JOINTS), j, k;
    if (n < 1 || n > HP_ROBOT_MAX_JOINTS || !r[ROB_NAME] || !text_field_ok(r + ROB_NAME, HP_ROBOT_NAME_LEN) ||
        !all_zero(r + ROB_JOINTS + 4, ROB_TEXT - ROB_JOINTS - 4) || !text_field_ok(r + ROB_TEXT, HP_ROBOT_TEXT_LEN))
        return 0;
    for (j = 0; j < HP_ROBOT_MAX_JOINTS; j++) {
        const uint8_t *sl = r + ROB_SLOTS + ROB_SLOT * j;
        if (j >= n) {
            if (!all_zero(sl, ROB_SLOT))
                return 0;
            continue;
        }
        if (!sl[0] || !text_field_ok(sl, HP_ROBOT_NAME_LEN) ||
            (int16_t)hp_le16(sl + SLOT_LOWER) > (int16_t)hp_le16(sl + SLOT_UPPER) ||
            (sl[SLOT_PART] >= HP_PARTS && sl[SLOT_PART] != HP_ROBOT_WHOLE_HAND) ||
            !all_zero(sl + SLOT_PART + 1, ROB_SLOT - SLOT_PART - 1))
            return 0;
        for (k = 0; k < j; k++)
            if (!strcmp((const char *)sl, (const char *)(r + ROB_SLOTS + ROB_SLOT * k)))
                return 0;
    }
    return 1;
}

/* Every value of robot r within its joint's limits. */
static int robot_values_ok(const uint8_t *r, uint32_t count)
{
    uint32_t n = hp_le32(r + ROB_JOINTS), j;
    size_t i;
    for (j = 0; j < n; j++) {
        const uint8_t *sl = r + ROB_SLOTS + ROB_SLOT * j;
        int16_t lo = (int16_t)hp_le16(sl + SLOT_LOWER), hi = (int16_t)hp_le16(sl + SLOT_UPPER);
        for (i = 0; i < count; i++) {
            int16_t v = (int16_t)hp_le16(r + ROB_VALUES + 2 * ((size_t)i * n + j));
            if (v < lo || v > hi)
                return 0;
        }
    }
    return 1;
}

/* The robot sections after the last entry section (prev_end): each whole
 * inside the file, back to back, filling robots_size exactly, names unique
 * among robots; with values, every value within its limits. */
static int robots_ok(const uint8_t *p, const hp_db_header *h, uint64_t prev_end, int values)
{
    uint64_t pos = h->robots_offset, end, q;
    uint32_t r;
    if (!h->robot_count)
        return 1;
    if (pos % HP_DB_ALIGN || pos < prev_end || pos > h->file_size || h->robots_size > h->file_size - pos)
        return 0;
    end = pos + h->robots_size;
    for (r = 0; r < h->robot_count; r++) {
        uint32_t n;
        uint64_t len;
        if (end - pos < ROB_VALUES)
            return 0;
        n = hp_le32(p + pos + ROB_JOINTS);
        if (n < 1 || n > HP_ROBOT_MAX_JOINTS || (len = robot_bytes(h->entry_count, n)) > end - pos ||
            !robot_descriptor_ok(p + pos) || (values && !robot_values_ok(p + pos, h->entry_count)))
            return 0;
        for (q = h->robots_offset; q < pos; q += robot_bytes(h->entry_count, hp_le32(p + q + ROB_JOINTS)))
            if (!strcmp((const char *)(p + q), (const char *)(p + pos)))
                return 0; /* names unique among the robots */
        pos += len;
    }
    return pos == end;
}

static int open_db(hp_db *db, const void *data, size_t size, unsigned flags, const hp_db_check_record *rec)
{
    const uint8_t *p = (const uint8_t *)data;
    uint64_t prev_end = HP_DB_HEADER_SIZE, off[NSECTIONS];
    int st, s;

    if (!db || !p)
        return HP_ERR_NULL;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    return HP_ERR_FORMAT; /* sections are used in place: little-endian hosts only */
#endif
    if (flags & ~HP_DB_TRUSTED)
        return HP_ERR_PARAM;
    if ((st = hp_db_read_header(p, size, &db->header)) != HP_OK)
        return st;
    if (!HP_ALIGNED8(p))
        return HP_ERR_ALIGN;
    if (db->header.file_size > (uint64_t)size)
        return HP_ERR_DB_TRUNCATED;
    for (s = 0; s < NSECTIONS; s++) {
        uint64_t o = hp_le64(p + OFF_SECTIONS + 16 * s), n = hp_le64(p + OFF_SECTIONS + 16 * s + 8);
        if (o % HP_DB_ALIGN || o < prev_end || n != (uint64_t)db->header.entry_count * SEC_ELEM[s] ||
            o > db->header.file_size || n > db->header.file_size - o)
            return HP_ERR_DB_CORRUPT;
        off[s] = o;
        prev_end = o + n;
    }
    if (!robots_ok(p, &db->header, prev_end, 0))
        return HP_ERR_DB_CORRUPT;
    if (!(flags & HP_DB_TRUSTED) &&
        hp_crc32(0, p + HP_DB_HEADER_SIZE, (size_t)(db->header.file_size - HP_DB_HEADER_SIZE)) !=
            db->header.data_crc32)
        return HP_ERR_DB_CRC;

    db->count = db->header.entry_count;
    db->area = (const uint16_t *)(const void *)(p + off[SEC_AREA]);
    db->th2 = (const uint16_t *)(const void *)(p + off[SEC_TH2]);
    db->sil_blocks = (const uint64_t *)(const void *)(p + off[SEC_SIL_BLOCKS]);
    db->ridge_blocks = (const uint64_t *)(const void *)(p + off[SEC_RIDGE_BLOCKS]);
    db->sil_cells = (const uint64_t *)(const void *)(p + off[SEC_SIL_CELLS]);
    db->ridge_cells = (const uint64_t *)(const void *)(p + off[SEC_RIDGE_CELLS]);
    db->block_sums = (const uint16_t *)(const void *)(p + off[SEC_BLOCK_SUMS]);
    db->silhouettes = (const uint64_t *)(const void *)(p + off[SEC_SILHOUETTES]);
    db->ridges = (const uint64_t *)(const void *)(p + off[SEC_RIDGES]);
    db->hlac = p + off[SEC_HLAC];
    db->joints = (const int16_t *)(const void *)(p + off[SEC_JOINTS]);
    db->weights = (const uint16_t *)(const void *)(p + off[SEC_WEIGHTS]);
    db->internal[0] = hp_search_kernels_select(); /* once, here: not on every search */
    db->internal[1] = db->header.robot_count ? p + db->header.robots_offset : NULL;
    /* a record of a full check of these very bytes (their data CRC has just
     * been computed and matched the header's) stands for the derived checks */
    if (rec && rec->file_size == db->header.file_size && rec->header_crc32 == hp_le32(p + OFF_HEADER_CRC) &&
        rec->data_crc32 == db->header.data_crc32)
        return HP_OK;
    if (!(flags & HP_DB_TRUSTED) && (!derived_ok(db) || !robots_ok(p, &db->header, prev_end, 1)))
        return HP_ERR_DB_CORRUPT;
    return HP_OK;
}

/* Robot index's section: hp_db_open checked that they all fit. */
static const uint8_t *robot_section(const hp_db *db, int index)
{
    const uint8_t *r = HP_DB_ROBOTS(db);
    int i;
    if (!r || index < 0 || (uint32_t)index >= db->header.robot_count)
        return NULL;
    for (i = 0; i < index; i++)
        r += robot_bytes(db->count, hp_le32(r + ROB_JOINTS));
    return r;
}

int hp_db_robot(const hp_db *db, int index, hp_robot *out)
{
    const uint8_t *r;
    int j;
    if (!db || !out)
        return HP_ERR_NULL;
    if (!(r = robot_section(db, index)))
        return HP_ERR_PARAM;
    memset(out, 0, sizeof *out);
    out->name = (const char *)r;
    out->description = (const char *)(r + ROB_TEXT);
    out->joints = (int)hp_le32(r + ROB_JOINTS);
    for (j = 0; j < out->joints; j++) {
        const uint8_t *sl = r + ROB_SLOTS + ROB_SLOT * j;
        out->joint_names[j] = (const char *)sl;
        out->lower_cdeg[j] = (int16_t)hp_le16(sl + SLOT_LOWER);
        out->upper_cdeg[j] = (int16_t)hp_le16(sl + SLOT_UPPER);
        out->part[j] = sl[SLOT_PART];
    }
    out->values = (const int16_t *)(const void *)(r + ROB_VALUES);
    return HP_OK;
}

int hp_db_find_robot(const hp_db *db, const char *name)
{
    int i;
    if (!db || !name)
        return HP_ERR_NULL;
    for (i = 0; (uint32_t)i < db->header.robot_count; i++)
        if (!strcmp((const char *)robot_section(db, i), name))
            return i;
    return HP_ERR_PARAM;
}

int hp_db_open(hp_db *db, const void *data, size_t size, unsigned flags)
{
    return open_db(db, data, size, flags, NULL);
}

int hp_db_open_checked(hp_db *db, const void *data, size_t size, const hp_db_check_record *rec)
{
    if (!rec)
        return HP_ERR_NULL;
    return open_db(db, data, size, 0, rec);
}

static void put_text(uint8_t *dst, const char *src, size_t n)
{
    size_t len = 0;
    while (len < n - 1 && src[len])
        len++;
    memcpy(dst, src, len); /* the rest stays zero */
}

int hp_db_write(void *out, size_t size, const hp_db_header *h, const hp_db_source *src)
{
    uint8_t *p = (uint8_t *)out;
    hp_camera cam;
    uint64_t off[NSECTIONS], len[NSECTIONS], total;
    uint32_t i, n;
    size_t k;
    int s, b, j;

    if (!p || !h || !src)
        return HP_ERR_NULL;
    n = src->count;
    if (n > HP_DB_MAX_ENTRIES)
        return HP_ERR_PARAM;
    if (n && (!src->silhouettes || !src->ridges || !src->hlac || !src->joints))
        return HP_ERR_NULL;
    if (h->norm_mode > HP_NORM_FIXED || h->fixed_rect.width < 0 || h->fixed_rect.height < 0 ||
        h->c_q16 > (1u << 24) || h->c1_q24 > (1u << 28) || h->c2_q24 > (1u << 28) ||
        h->c3_q8 > (1u << 24) || h->c4_q8 > (1u << 24) || (h->flags & ~(uint32_t)HP_DB_FLAG_PARTS) ||
        h->edge_min_area > EDGE_MIN_AREA_MAX || !camera_ok(h))
        return HP_ERR_PARAM;
    for (j = 0; j < HP_PARTS; j++)
        if (!(h->flags & HP_DB_FLAG_PARTS) != !h->part_blocks[j])
            return HP_ERR_PARAM;
    for (k = 0; k < (size_t)n * HP_HLAC_SIZE; k++)
        if (src->hlac[k] > 64)
            return HP_ERR_PARAM;
    for (k = 0; src->weights && k < (size_t)n; k++)
        if (src->weights[k] == 0)
            return HP_ERR_PARAM;
    total = layout(n, off, len);
    if (total > (uint64_t)size)
        return HP_ERR_BUFFER;
    if (!HP_ALIGNED8(p))
        return HP_ERR_ALIGN;
    memset(p, 0, (size_t)total);

    memcpy(p + OFF_MAGIC, MAGIC, 8);
    hp_put_le32(p + OFF_VERSION, HP_DB_VERSION);
    hp_put_le32(p + OFF_HEADER_SIZE, HP_DB_HEADER_SIZE);
    hp_put_le64(p + OFF_FILE_SIZE, total);
    hp_put_le32(p + OFF_COUNT, n);
    hp_put_le32(p + OFF_JOINTS, HP_JOINTS);
    hp_put_le32(p + OFF_NORM, h->norm_mode);
    hp_put_le32(p + OFF_RECT, (uint32_t)h->fixed_rect.x);
    hp_put_le32(p + OFF_RECT + 4, (uint32_t)h->fixed_rect.y);
    hp_put_le32(p + OFF_RECT + 8, (uint32_t)h->fixed_rect.width);
    hp_put_le32(p + OFF_RECT + 12, (uint32_t)h->fixed_rect.height);
    hp_put_le32(p + OFF_EDGE, h->edge_min_area);
    hp_put_le32(p + OFF_FRAME_W, h->frame_width);
    hp_put_le32(p + OFF_FRAME_H, h->frame_height);
    hp_put_le32(p + OFF_SIL, HP_SIL_SIZE);
    hp_put_le32(p + OFF_BLOCKS, HP_HLAC_BLOCKS);
    hp_put_le32(p + OFF_PATTERNS, HP_HLAC_PATTERNS);
    hp_put_le32(p + OFF_LAYOUT, FEATURE_LAYOUT);
    hp_put_le32(p + OFF_C, h->c_q16);
    hp_put_le32(p + OFF_C1, h->c1_q24);
    hp_put_le32(p + OFF_C2, h->c2_q24);
    hp_put_le32(p + OFF_C3, h->c3_q8);
    hp_put_le32(p + OFF_C4, h->c4_q8);
    hp_put_le32(p + OFF_NSECTIONS, NSECTIONS);
    memcpy(p + OFF_BUILD_ID, h->build_id, 16);
    hp_put_le32(p + OFF_FLAGS, h->flags);
    for (j = 0; j < HP_PARTS; j++)
        hp_put_le64(p + OFF_PARTS + 8 * j, h->part_blocks[j]);
    for (s = 0; s < NSECTIONS; s++) {
        hp_put_le64(p + OFF_SECTIONS + 16 * s, off[s]);
        hp_put_le64(p + OFF_SECTIONS + 16 * s + 8, len[s]);
    }
    for (j = 0; j < HP_JOINTS; j++)
        put_text(p + OFF_NAMES + j * HP_DB_NAME_LEN, hp_joint_names[j], HP_DB_NAME_LEN);
    put_text(p + OFF_TEXT, h->description, HP_DB_TEXT_LEN);
    hp_put_le32(p + OFF_CAMERA, (uint32_t)h->camera.model);
    cam = h->camera;
    for (j = 0; j < CAM_DOUBLES; j++)
        put_f64(p + OFF_CAM_DOUBLES + 8 * j, *camera_double(&cam, j));
    put_f64(p + OFF_MOUNT, h->mount.yaw);
    put_f64(p + OFF_MOUNT + 8, h->mount.pitch);
    put_f64(p + OFF_MOUNT + 16, h->mount.roll);

    for (i = 0; i < n; i++) {
        const uint64_t *sil = src->silhouettes[i].row, *ridge = src->ridges[i].row;
        const uint8_t *hl = src->hlac + (size_t)i * HP_HLAC_SIZE;
        uint32_t area = popcount_rows(ridge);
        uint8_t *q;
        int y;
        p[off[SEC_AREA] + 2 * i] = (uint8_t)area;
        p[off[SEC_AREA] + 2 * i + 1] = (uint8_t)(area >> 8);
        p[off[SEC_TH2] + 2 * i] = (uint8_t)th2_of(h, area);
        p[off[SEC_TH2] + 2 * i + 1] = (uint8_t)(th2_of(h, area) >> 8);
        hp_put_le64(p + off[SEC_SIL_BLOCKS] + 8 * (uint64_t)i, block_mask(sil));
        hp_put_le64(p + off[SEC_RIDGE_BLOCKS] + 8 * (uint64_t)i, block_mask(ridge));
        {
            uint64_t sc[4], rc[4];
            int w;
            cell_mask(sil, sc);
            cell_mask(ridge, rc);
            for (w = 0; w < 4; w++) {
                hp_put_le64(p + off[SEC_SIL_CELLS] + 32 * (uint64_t)i + 8 * (uint64_t)w, sc[w]);
                hp_put_le64(p + off[SEC_RIDGE_CELLS] + 32 * (uint64_t)i + 8 * (uint64_t)w, rc[w]);
            }
        }
        q = p + off[SEC_BLOCK_SUMS] + 384 * (uint64_t)i;
        for (b = 0; b < 64 * 3; b++) {
            uint16_t bs = block_sum(hl, b / 3, b % 3);
            q[2 * b] = (uint8_t)bs;
            q[2 * b + 1] = (uint8_t)(bs >> 8);
        }
        for (y = 0; y < HP_SIL_SIZE; y++) {
            hp_put_le64(p + off[SEC_SILHOUETTES] + 512 * (uint64_t)i + 8 * (uint64_t)y, sil[y]);
            hp_put_le64(p + off[SEC_RIDGES] + 512 * (uint64_t)i + 8 * (uint64_t)y, ridge[y]);
        }
        memcpy(p + off[SEC_HLAC] + (uint64_t)HP_HLAC_SIZE * i, hl, HP_HLAC_SIZE);
        for (j = 0; j < HP_JOINTS; j++) {
            uint16_t v = (uint16_t)src->joints[(size_t)i * HP_JOINTS + (size_t)j];
            p[off[SEC_JOINTS] + 40 * (uint64_t)i + 2 * (uint64_t)j] = (uint8_t)v;
            p[off[SEC_JOINTS] + 40 * (uint64_t)i + 2 * (uint64_t)j + 1] = (uint8_t)(v >> 8);
        }
        {
            uint16_t w = src->weights ? src->weights[i] : 1;
            p[off[SEC_WEIGHTS] + 2 * (uint64_t)i] = (uint8_t)w;
            p[off[SEC_WEIGHTS] + 2 * (uint64_t)i + 1] = (uint8_t)(w >> 8);
        }
    }
    hp_put_le32(p + OFF_DATA_CRC, hp_crc32(0, p + HP_DB_HEADER_SIZE, (size_t)(total - HP_DB_HEADER_SIZE)));
    hp_put_le32(p + OFF_HEADER_CRC, header_crc(p));
    return HP_OK;
}

/* test_db.c - database format: write, open, header, and refusal of
 * damaged files (truncations, bit flips, edited fields) without ever
 * reading out of bounds. */
#include "db_util.h"

#include "search_check.h"
#include "hp_internal.h" /* HP_DB_ROBOTS */

/* The CRC bit by bit, from its definition (reflected, polynomial 0xEDB88320). */
static uint32_t crc_bitwise(uint32_t crc, const uint8_t *p, size_t n)
{
    int k;
    crc = ~crc;
    while (n--) {
        crc ^= *p++;
        for (k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

static void crc32_is_zlibs(void **state)
{
    uint8_t buf[300];
    int i, len, off;
    (void)state;
    assert_int_equal(hp_crc32(0, "123456789", 9), 0xcbf43926u); /* the standard check value */
    assert_int_equal(hp_crc32(0, "", 0), 0);
    assert_int_equal(hp_crc32(hp_crc32(0, "1234", 4), "56789", 5), 0xcbf43926u);
    /* every length and alignment near the 8-byte steps (on arm64: the
     * CRC32 instructions where the CPU has them, else the tables) */
    tu_seed(3);
    for (i = 0; i < (int)sizeof buf; i++)
        buf[i] = (uint8_t)tu_range(0, 255);
    for (off = 0; off < 8; off++)
        for (len = 0; len < 280; len += 1 + len / 40)
            assert_int_equal(hp_crc32(0x12345678u, buf + off, (size_t)len), crc_bitwise(0x12345678u, buf + off, (size_t)len));
}

static void write_then_open_round_trips(void **state)
{
    tdb t = tdb_make(37, 3, 0);
    hp_db_header h;
    uint32_t i;
    int j, y;
    (void)state;
    assert_int_equal(t.db.count, 37);
    assert_int_equal(t.db.header.entry_count, 37);
    assert_int_equal(t.db.header.c_q16, 16384);
    assert_int_equal(t.db.header.c3_q8, 204800);
    assert_int_equal(t.db.header.norm_mode, HP_NORM_FIXED);
    assert_string_equal(t.db.header.description, "test: random hand-like silhouettes");
    assert_int_equal(t.db.header.file_size, t.size);
    for (j = 0; j < HP_JOINTS; j++)
        assert_string_equal(t.db.header.joint_names[j], hp_joint_names[j]);
    for (i = 0; i < t.n; i++) {
        uint32_t area = 0;
        for (y = 0; y < 64; y++) {
            assert_int_equal(t.db.silhouettes[i * 64 + y], t.sil[i].row[y]);
            assert_int_equal(t.db.ridges[i * 64 + y], t.ridge[i].row[y]);
            area += (uint32_t)__builtin_popcountll(t.ridge[i].row[y]);
        }
        assert_int_equal(t.db.area[i], area);
        /* th2 = floor(0.002 A^2 + 0.03 A) in the header's Q24 */
        assert_int_equal(t.db.th2[i], (uint16_t)(((uint64_t)33554 * area * area + 503316ull * area) >> 24));
        assert_memory_equal(t.db.hlac + i * HP_HLAC_SIZE, t.hlac + i * HP_HLAC_SIZE, HP_HLAC_SIZE);
        assert_memory_equal(t.db.joints + i * HP_JOINTS, t.joints + i * HP_JOINTS, HP_JOINTS * 2);
    }
    assert_true(((uintptr_t)t.db.hlac - (uintptr_t)t.buf) % HP_DB_ALIGN == 0);
    assert_true(((uintptr_t)t.db.joints - (uintptr_t)t.buf) % HP_DB_ALIGN == 0);
    assert_int_equal(hp_db_read_header(t.buf, HP_DB_HEADER_SIZE, &h), HP_OK);
    assert_int_equal(h.entry_count, 37);
    assert_int_equal(hp_db_open(&t.db, t.buf, t.size, HP_DB_TRUSTED), HP_OK);
    tdb_free(&t);
}

static void empty_database_opens(void **state)
{
    tdb t = tdb_make(0, 1, 0);
    hp_features q;
    hp_match m;
    (void)state;
    assert_int_equal(t.db.count, 0);
    assert_int_equal(t.size, HP_DB_HEADER_SIZE);
    memset(&q, 0, sizeof q);
    assert_int_equal(hp_search(&t.db, &q, -1, &m), HP_NO_MATCH);
    assert_int_equal(m.index, -1);
    tdb_free(&t);
}

static void camera_and_mount_round_trip(void **state)
{
    tdb t = tdb_make(3, 4, 0);
    hp_db_source src = tdb_source(&t);
    hp_db_header h;
    hp_db db;
    void *buf = tu_alloc(t.size);
    hp_camera spec;
    (void)state;
    hp_camera_default(&spec);
    assert_int_equal(t.db.header.version, HP_DB_VERSION);
    assert_memory_equal(&t.db.header.camera, &spec, sizeof spec); /* the default: the spec's */
    h = t.db.header;
    h.camera.model = HP_CAMERA_FISHEYE;
    h.camera.fx = 458.4;
    h.camera.fy = 458.9;
    h.camera.cx = 361.25;
    h.camera.cy = 238.5;
    h.camera.k[0] = 0.012;
    h.camera.k[3] = -0.0004;
    h.mount.yaw = 1.5;
    h.mount.pitch = -6.25;
    h.mount.roll = 0.75;
    assert_int_equal(hp_db_write(buf, t.size, &h, &src), HP_OK);
    assert_int_equal(hp_db_open(&db, buf, t.size, 0), HP_OK);
    assert_memory_equal(&db.header.camera, &h.camera, sizeof h.camera);
    assert_true(db.header.mount.yaw == 1.5 && db.header.mount.pitch == -6.25 && db.header.mount.roll == 0.75);
    /* a camera of another size than the frames, or one hp_camera_check refuses, is not written */
    h.camera.width = 640;
    assert_int_equal(hp_db_write(buf, t.size, &h, &src), HP_ERR_PARAM);
    h.camera.width = 720;
    h.camera.k[4] = 0.1; /* a fifth fisheye coefficient */
    assert_int_equal(hp_db_write(buf, t.size, &h, &src), HP_ERR_PARAM);
    h.camera.k[4] = 0;
    h.mount.pitch = 95;
    assert_int_equal(hp_db_write(buf, t.size, &h, &src), HP_ERR_PARAM);
    free(buf);
    tdb_free(&t);
}

/* The camera fields of a written file: 1888 model, 1896 nine doubles, 1968 the mount. */
static void format_2_is_the_spec_camera(void **state)
{
    tdb t = tdb_make(5, 6, 0);
    uint8_t *copy = (uint8_t *)tu_alloc(t.size);
    hp_camera spec;
    hp_db db;
    hp_match a, b;
    if (!copy) {
        fail();
        return;
    }
    hp_features q;
    (void)state;
    hp_camera_default(&spec);
    memcpy(copy, t.buf, t.size);
    memset(copy + 1888, 0, 1996 - 1888);
    copy[8] = 2;
    tdb_fix_header_crc(copy);
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_OK);
    assert_int_equal(db.header.version, 2);
    assert_memory_equal(&db.header.camera, &spec, sizeof spec);
    assert_true(db.header.mount.yaw == 0 && db.header.mount.pitch == 0 && db.header.mount.roll == 0);
    h64_features(&t.sil[2], &q);
    assert_int_equal(hp_search(&db, &q, -1, &a), HP_OK);
    assert_int_equal(hp_search(&t.db, &q, -1, &b), HP_OK);
    assert_int_equal(a.index, b.index);
    /* a format-2 file with anything in the bytes format 3 gave the camera */
    copy[1900] = 1;
    tdb_fix_header_crc(copy);
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_CORRUPT);
    /* format 3 with a camera that is no camera */
    memcpy(copy, t.buf, t.size);
    memset(copy + 1896, 0, 8); /* fx = 0 */
    tdb_fix_header_crc(copy);
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_CORRUPT);
    memcpy(copy, t.buf, t.size);
    copy[1888] = 2; /* no such model */
    tdb_fix_header_crc(copy);
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_CORRUPT);
    copy[8] = 6; /* a version from the future */
    tdb_fix_header_crc(copy);
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_VERSION);
    free(copy);
    tdb_free(&t);
}

static void bad_arguments_and_headers(void **state)
{
    tdb t = tdb_make(4, 9, 0);
    hp_db db;
    hp_db_header h;
    uint8_t *copy = (uint8_t *)tu_alloc(t.size + 8);
    (void)state;
    assert_int_equal(hp_db_open(NULL, t.buf, t.size, 0), HP_ERR_NULL);
    assert_int_equal(hp_db_open(&db, NULL, t.size, 0), HP_ERR_NULL);
    assert_int_equal(hp_db_open(&db, t.buf, t.size, 0x80), HP_ERR_PARAM);
    assert_int_equal(hp_db_read_header(NULL, 10, &h), HP_ERR_NULL);
    memcpy(copy + 1, t.buf, t.size); /* misaligned */
    assert_int_equal(hp_db_open(&db, copy + 1, t.size, 0), HP_ERR_ALIGN);
    memcpy(copy, t.buf, t.size);
    copy[0] = 'X';
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_MAGIC);
    memcpy(copy, t.buf, t.size);
    copy[8] = 1; /* version 1: the format before weights and the part table */
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_VERSION);
    memcpy(copy, t.buf, t.size);
    assert_int_equal(hp_db_open(&db, copy, t.size - 1, 0), HP_ERR_DB_TRUNCATED);
    assert_int_equal(hp_db_open(&db, copy, 100, 0), HP_ERR_DB_TRUNCATED);
    assert_int_equal(hp_db_open(&db, copy, 5, 0), HP_ERR_DB_TRUNCATED);
    copy[HP_DB_HEADER_SIZE + 3] ^= 0x10; /* a data byte */
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_CRC);
    assert_int_equal(hp_db_open(&db, copy, t.size, HP_DB_TRUSTED), HP_OK); /* trusted: not checked */
    memcpy(copy, t.buf, t.size);
    copy[900] ^= 1; /* the description: header CRC */
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_CORRUPT);
    assert_int_equal(hp_db_size(HP_DB_MAX_ENTRIES + 1), 0);
    free(copy);
    tdb_free(&t);
}

static void writer_refuses_bad_input(void **state)
{
    tdb t = tdb_make(3, 5, 0);
    hp_db_header h;
    hp_db_source src;
    uint8_t *out = (uint8_t *)tu_alloc(t.size + 8);
    (void)state;
    hp_db_header_default(&h, 3);
    src = tdb_source(&t);
    assert_int_equal(hp_db_write(out, t.size, &h, &src), HP_OK);
    assert_int_equal(hp_db_write(out, t.size - 1, &h, &src), HP_ERR_BUFFER);
    assert_int_equal(hp_db_write(out + 4, t.size, &h, &src), HP_ERR_ALIGN);
    assert_int_equal(hp_db_write(NULL, t.size, &h, &src), HP_ERR_NULL);
    h.norm_mode = 7;
    assert_int_equal(hp_db_write(out, t.size, &h, &src), HP_ERR_PARAM);
    hp_db_header_default(&h, 3);
    {
        uint16_t w[3] = {1, 0, 4}; /* an entry stands for at least one pose */
        src.weights = w;
        assert_int_equal(hp_db_write(out, t.size, &h, &src), HP_ERR_PARAM);
        w[1] = 65535;
        assert_int_equal(hp_db_write(out, t.size, &h, &src), HP_OK);
        {
            hp_db db;
            assert_int_equal(hp_db_open(&db, out, t.size, 0), HP_OK);
            assert_int_equal(db.weights[0], 1);
            assert_int_equal(db.weights[1], 65535);
            assert_int_equal(db.weights[2], 4);
        }
        src.weights = NULL;
    }
    t.hlac[5] = 65;
    assert_int_equal(hp_db_write(out, t.size, &h, &src), HP_ERR_PARAM);
    src.hlac = NULL;
    assert_int_equal(hp_db_write(out, t.size, &h, &src), HP_ERR_NULL);
    free(out);
    tdb_free(&t);
}

/* An accepted database must search exactly as the reference. */
static void assert_exact_or_refused(int st, const hp_db *db, const tdb *orig)
{
    if (st == HP_OK) {
        int k;
        for (k = 0; k < 3; k++) {
            hp_features q;
            h64_features(&orig->sil[(uint32_t)k % orig->n], &q);
            check_search_equal(db, &q, k - 1);
        }
    } else {
        assert_true(st < 0);
    }
}

static void every_truncation_is_refused(void **state)
{
    tdb t = tdb_make(6, 21, 0);
    size_t len;
    hp_db db;
    (void)state;
    for (len = 0; len < t.size; len++) {
        uint8_t *copy = (uint8_t *)tu_alloc(len);
        int st;
        memcpy(copy, t.buf, len);
        st = hp_db_open(&db, copy, len, 0);
        assert_true(st == HP_ERR_DB_TRUNCATED);
        st = hp_db_open(&db, copy, len, HP_DB_TRUSTED);
        assert_true(st == HP_ERR_DB_TRUNCATED);
        free(copy);
    }
    tdb_free(&t);
}

static void bit_flips_are_refused(void **state)
{
    tdb t = tdb_make(6, 22, 0);
    uint8_t *copy = (uint8_t *)tu_alloc(t.size);
    hp_db db;
    int i, refused = 0, trusted_ok = 0;
    (void)state;
    tu_seed(77);
    for (i = 0; i < 4000; i++) {
        size_t pos = (size_t)tu_rand() % t.size;
        int st;
        memcpy(copy, t.buf, t.size);
        copy[pos] ^= (uint8_t)(1u << (tu_rand() % 8));
        if (i & 1) /* a second flip */
            copy[(size_t)tu_rand() % t.size] ^= (uint8_t)(1u << (tu_rand() % 8));
        st = hp_db_open(&db, copy, t.size, 0);
        refused += st != HP_OK;
        assert_exact_or_refused(st, &db, &t);
        /* trusted: structure still checked, contents not: it must not crash */
        if (hp_db_open(&db, copy, t.size, HP_DB_TRUSTED) == HP_OK) {
            hp_features q;
            hp_match m;
            h64_features(&t.sil[0], &q);
            hp_search(&db, &q, -1, &m);
            trusted_ok++;
        }
    }
    print_message("bit flips: %d of 4000 refused, %d opened as trusted\n", refused, trusted_ok);
    assert_true(refused >= 3990); /* a double flip may cancel itself */
    free(copy);
    tdb_free(&t);
}

static void edited_fields_with_fixed_crcs(void **state)
{
    tdb t = tdb_make(6, 23, 0);
    uint8_t *copy = (uint8_t *)tu_alloc(t.size);
    hp_db db;
    int i, refused = 0;
    (void)state;
    tu_seed(78);
    for (i = 0; i < 4000; i++) {
        int st;
        memcpy(copy, t.buf, t.size);
        if (i % 2 == 0) { /* a header byte, CRC made right again */
            size_t pos = (size_t)tu_rand() % HP_DB_HEADER_SIZE;
            if (pos >= 16 && pos < 24)
                continue;
            copy[pos] = (uint8_t)tu_rand();
            tdb_fix_header_crc(copy);
        } else { /* a data byte, both CRCs made right again */
            size_t pos = HP_DB_HEADER_SIZE + (size_t)tu_rand() % (t.size - HP_DB_HEADER_SIZE);
            copy[pos] ^= (uint8_t)(1u << (tu_rand() % 8));
            tdb_fix_crcs(copy, t.size);
        }
        st = hp_db_open(&db, copy, t.size, 0);
        refused += st != HP_OK;
        assert_exact_or_refused(st, &db, &t);
        if (hp_db_open(&db, copy, t.size, HP_DB_TRUSTED) == HP_OK) { /* no crash */
            hp_features q;
            hp_match m;
            h64_features(&t.sil[1], &q);
            hp_search(&db, &q, 0, &m);
            hp_search_exhaustive(&db, &q, &m);
        }
    }
    print_message("edited fields: %d of about 4000 refused, the rest searched exactly\n", refused);
    free(copy);
    tdb_free(&t);
}

static hp_db_check_record record_of(const uint8_t *p, size_t size)
{
    hp_db_check_record r;
    r.file_size = size;
    r.header_crc32 = (uint32_t)p[16] | (uint32_t)p[17] << 8 | (uint32_t)p[18] << 16 | (uint32_t)p[19] << 24;
    r.data_crc32 = (uint32_t)p[20] | (uint32_t)p[21] << 8 | (uint32_t)p[22] << 16 | (uint32_t)p[23] << 24;
    return r;
}

/* A record of a full check stands for the derived checks of exactly the
 * bytes it names, and for nothing else. Shown with a derived section made
 * wrong under right CRCs: refused without the record, accepted with it,
 * refused again by a record of any other size or checksum; bytes changed
 * after the record fail the CRC the open still computes. */
static void a_record_stands_for_the_derived_checks_of_its_bytes(void **state)
{
    tdb t = tdb_make(6, 24, 0);
    uint8_t *copy = (uint8_t *)tu_alloc(t.size);
    hp_db db;
    hp_db_check_record rec, other;
    size_t pos;
    (void)state;
    assert_int_equal(hp_db_open(&db, t.buf, t.size, 0), HP_OK);
    rec = record_of((const uint8_t *)t.buf, t.size);
    assert_int_equal(hp_db_open_checked(&db, t.buf, t.size, &rec), HP_OK);
    assert_exact_or_refused(HP_OK, &db, &t);
    assert_int_equal(hp_db_open_checked(&db, t.buf, t.size, NULL), HP_ERR_NULL);

    pos = (size_t)((const uint8_t *)db.th2 - (const uint8_t *)t.buf);
    memcpy(copy, t.buf, t.size);
    copy[pos] ^= 1u; /* entry 0's th2 */
    tdb_fix_crcs(copy, t.size);
    assert_int_equal(hp_db_open(&db, copy, t.size, 0), HP_ERR_DB_CORRUPT);
    assert_int_equal(hp_db_open_checked(&db, copy, t.size, &rec), HP_ERR_DB_CORRUPT); /* the good file's record */
    rec = record_of(copy, t.size);
    assert_int_equal(hp_db_open_checked(&db, copy, t.size, &rec), HP_OK); /* vouched for: not checked again */
    other = rec;
    other.file_size++;
    assert_int_equal(hp_db_open_checked(&db, copy, t.size, &other), HP_ERR_DB_CORRUPT);
    other = rec;
    other.header_crc32 ^= 1u;
    assert_int_equal(hp_db_open_checked(&db, copy, t.size, &other), HP_ERR_DB_CORRUPT);
    other = rec;
    other.data_crc32 ^= 1u;
    assert_int_equal(hp_db_open_checked(&db, copy, t.size, &other), HP_ERR_DB_CORRUPT);
    copy[pos + 1] ^= 1u; /* changed after the record */
    assert_int_equal(hp_db_open_checked(&db, copy, t.size, &rec), HP_ERR_DB_CRC);
    free(copy);
    tdb_free(&t);
}

/* Robot sections: written, validated, found by name, read back as given. */
static void robots_round_trip(void **state)
{
    tdb t = tdb_make(7, 12, 0);
    static const uint8_t parts_a[3] = {0, 4, HP_ROBOT_WHOLE_HAND}, parts_b[2] = {1, 2};
    int16_t vals[7 * 3];
    hp_robot r;
    int i;
    (void)state;
    assert_int_equal(t.db.header.robot_count, 0);
    assert_null(HP_DB_ROBOTS(&t.db));
    assert_int_equal(hp_db_find_robot(&t.db, "hand_a"), HP_ERR_PARAM);
    for (i = 0; i < 7 * 3; i++)
        vals[i] = (int16_t)(-2800 + 37 * i);
    tdb_add_robot(&t, "hand_a", 3, parts_a, vals);
    tdb_add_robot(&t, "hand_b", 2, parts_b, NULL);
    assert_int_equal(t.db.header.version, HP_DB_VERSION);
    assert_int_equal(t.db.header.robot_count, 2);
    assert_int_equal(hp_db_find_robot(&t.db, "hand_a"), 0);
    assert_int_equal(hp_db_find_robot(&t.db, "hand_b"), 1);
    assert_int_equal(hp_db_find_robot(&t.db, "hand_c"), HP_ERR_PARAM);
    assert_int_equal(hp_db_find_robot(NULL, "hand_a"), HP_ERR_NULL);
    assert_int_equal(hp_db_find_robot(&t.db, NULL), HP_ERR_NULL);
    assert_int_equal(hp_db_robot(&t.db, 0, &r), HP_OK);
    assert_string_equal(r.name, "hand_a");
    assert_string_equal(r.description, "test robot hand_a");
    assert_int_equal(r.joints, 3);
    assert_string_equal(r.joint_names[2], "hand_a_j2");
    assert_int_equal(r.lower_cdeg[1], -19900);
    assert_int_equal(r.upper_cdeg[1], 20000);
    assert_int_equal(r.part[2], HP_ROBOT_WHOLE_HAND);
    assert_memory_equal(r.values, vals, sizeof vals);
    assert_int_equal(hp_db_robot(&t.db, 1, &r), HP_OK);
    assert_string_equal(r.name, "hand_b");
    assert_int_equal(r.part[1], 2);
    assert_int_equal(hp_db_robot(&t.db, 2, &r), HP_ERR_PARAM);
    assert_int_equal(hp_db_robot(&t.db, -1, &r), HP_ERR_PARAM);
    assert_int_equal(hp_db_robot(&t.db, 0, NULL), HP_ERR_NULL);
    tdb_free(&t);
}

/* Each broken rule of a robot section, with the checksums made right: refused. */
static void robot_damage_is_refused(void **state)
{
    tdb t = tdb_make(5, 13, 0);
    static const uint8_t parts[4] = {0, 1, 2, HP_ROBOT_WHOLE_HAND};
    uint8_t *c;
    size_t base, k;
    hp_db db;
    int flips;
    (void)state;
    base = t.size;
    tdb_add_robot(&t, "hand", 4, parts, NULL);
    tdb_add_robot(&t, "hand2", 4, parts, NULL);
    c = (uint8_t *)tu_alloc(t.size);
#define EDIT(stmt, want)                                                         \
    do {                                                                         \
        memcpy(c, t.buf, t.size);                                                \
        stmt;                                                                    \
        tdb_fix_crcs(c, t.size);                                                 \
        assert_int_equal(hp_db_open(&db, c, t.size, 0), want);                   \
    } while (0)
    EDIT((void)0, HP_OK);
    EDIT(tdb_put16(c + base + 2880, 20001), HP_ERR_DB_CORRUPT);         /* a value above its limit */
    EDIT(tdb_put16(c + base + 2880 + 2, -19901), HP_ERR_DB_CORRUPT);    /* joint 1 below its limit */
    EDIT(tdb_put16(c + base + 320 + 32, 20001), HP_ERR_DB_CORRUPT);     /* lower > upper */
    EDIT(c[base + 320 + 36] = 5, HP_ERR_DB_CORRUPT);                     /* no such part */
    EDIT(c[base + 320 + 37] = 1, HP_ERR_DB_CORRUPT);                     /* a reserved byte */
    EDIT(c[base + 320 + 40 * 4] = 'x', HP_ERR_DB_CORRUPT);               /* an unused slot */
    EDIT(strcpy((char *)c + base + 320 + 40, "hand_j0"), HP_ERR_DB_CORRUPT); /* joint names repeat */
    EDIT(c[base] = 0, HP_ERR_DB_CORRUPT);                                /* no name */
    EDIT(memset(c + base, 'a', 32), HP_ERR_DB_CORRUPT);                  /* no terminator */
    EDIT(c[base + 64 + 255] = 'x', HP_ERR_DB_CORRUPT);                   /* description unterminated */
    EDIT(c[base + 32] = 0, HP_ERR_DB_CORRUPT);                           /* no joints */
    EDIT(c[base + 32] = 65, HP_ERR_DB_CORRUPT);                          /* too many */
    EDIT(c[base + 32] = 3, HP_ERR_DB_CORRUPT);                           /* fewer than the layout holds */
    EDIT(c[base + 36] = 1, HP_ERR_DB_CORRUPT);                           /* a reserved byte */
    EDIT(strcpy((char *)c + t.size - (t.size - base) / 2, "hand"), HP_ERR_DB_CORRUPT); /* robot names repeat */
    EDIT(c[376] = 3, HP_ERR_DB_CORRUPT);                                 /* more robots than sections */
    EDIT(c[376] = 1, HP_ERR_DB_CORRUPT);                                 /* fewer */
    EDIT(c[376] = 0, HP_ERR_DB_CORRUPT);                                 /* count 0, offset set */
    EDIT(c[368] = (uint8_t)(c[368] + 64), HP_ERR_DB_CORRUPT);            /* size past the file */
    EDIT(c[360] = (uint8_t)(c[360] + 8), HP_ERR_DB_CORRUPT);             /* offset not aligned */
    EDIT(c[380] = 1, HP_ERR_DB_CORRUPT);                                 /* a reserved byte */
    EDIT(c[8] = 3, HP_ERR_DB_CORRUPT);                                   /* robots in a format-3 file */
    EDIT(c[363] = 0x80, HP_ERR_DB_CORRUPT);                              /* offset far past the file */
    /* the limits are the data check's: a trusted open takes a value outside them */
    memcpy(c, t.buf, t.size);
    tdb_put16(c + base + 2880, 20001);
    tdb_fix_crcs(c, t.size);
    assert_int_equal(hp_db_open(&db, c, t.size, HP_DB_TRUSTED), HP_OK);
    /* any truncation and any flipped byte of the robot part, checksums made
     * right: refused, or opened with every robot readable */
    for (k = base; k < t.size; k += 7)
        assert_true(hp_db_open(&db, t.buf, k, 0) != HP_OK);
    for (flips = 0; flips < 2000; flips++) {
        size_t at = base + (size_t)tu_range(0, (int)(t.size - base - 1));
        int st, q;
        memcpy(c, t.buf, t.size);
        c[at] ^= (uint8_t)(1u << tu_range(0, 7));
        tdb_fix_crcs(c, t.size);
        st = hp_db_open(&db, c, t.size, (unsigned)(flips & 1));
        for (q = 0; st == HP_OK && q < (int)db.header.robot_count; q++) {
            hp_robot r;
            assert_int_equal(hp_db_robot(&db, q, &r), HP_OK);
            assert_true(r.joints >= 1 && r.joints <= HP_ROBOT_MAX_JOINTS);
            assert_int_equal(hp_db_find_robot(&db, r.name), q);
        }
    }
#undef EDIT
    free(c);
    tdb_free(&t);
}

/* A format-3 file (no robot fields) still opens, as one without robots. */
static void format_3_opens_without_robots(void **state)
{
    tdb t = tdb_make(4, 14, 0);
    hp_db db;
    (void)state;
    ((uint8_t *)t.buf)[8] = 3;
    memset((uint8_t *)t.buf + 1992, 0, 4); /* no edge-region area before format 5 */
    tdb_fix_header_crc((uint8_t *)t.buf);
    assert_int_equal(hp_db_open(&db, t.buf, t.size, 0), HP_OK);
    assert_int_equal(db.header.version, 3);
    assert_int_equal(db.header.robot_count, 0);
    assert_null(HP_DB_ROBOTS(&db));
    tdb_free(&t);
}

/* Format 5 records the edge-region area its features were made with (at
 * 1992); a format-4 file has none there and opens with the area every
 * earlier database was made with. */
static void format_5_records_the_edge_region_area(void **state)
{
    tdb t = tdb_make(4, 15, 0);
    uint8_t *buf = (uint8_t *)tu_alloc(t.size);
    hp_db_header h;
    hp_db_source src = {0};
    hp_db db;
    (void)state;
    assert_int_equal(t.db.header.version, 5);
    assert_int_equal(t.db.header.edge_min_area, HP_CONFIG_EDGE_REGION_AREA);
    hp_db_header_default(&h, (uint32_t)t.n);
    h.edge_min_area = 0;
    src.count = (uint32_t)t.n;
    src.silhouettes = t.sil;
    src.ridges = t.ridge;
    src.hlac = t.hlac;
    src.joints = t.joints;
    assert_int_equal(hp_db_write(buf, t.size, &h, &src), HP_OK);
    assert_int_equal(hp_db_open(&db, buf, t.size, 0), HP_OK);
    assert_int_equal(db.header.edge_min_area, 0);
    h.edge_min_area = (1u << 24) + 1;
    assert_int_equal(hp_db_write(buf, t.size, &h, &src), HP_ERR_PARAM);
    ((uint8_t *)t.buf)[8] = 4;
    tdb_fix_header_crc((uint8_t *)t.buf);
    assert_int_equal(hp_db_open(&db, t.buf, t.size, 0), HP_ERR_DB_CORRUPT); /* 1000 where 4 has zero */
    memset((uint8_t *)t.buf + 1992, 0, 4);
    tdb_fix_header_crc((uint8_t *)t.buf);
    assert_int_equal(hp_db_open(&db, t.buf, t.size, 0), HP_OK);
    assert_int_equal(db.header.version, 4);
    assert_int_equal(db.header.edge_min_area, HP_DB_EDGE_MIN_AREA_V4);
    free(buf);
    tdb_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(crc32_is_zlibs),
        cmocka_unit_test(write_then_open_round_trips),
        cmocka_unit_test(format_5_records_the_edge_region_area),
        cmocka_unit_test(empty_database_opens),
        cmocka_unit_test(camera_and_mount_round_trip),
        cmocka_unit_test(format_2_is_the_spec_camera),
        cmocka_unit_test(bad_arguments_and_headers),
        cmocka_unit_test(writer_refuses_bad_input),
        cmocka_unit_test(every_truncation_is_refused),
        cmocka_unit_test(bit_flips_are_refused),
        cmocka_unit_test(edited_fields_with_fixed_crcs),
        cmocka_unit_test(a_record_stands_for_the_derived_checks_of_its_bytes),
        cmocka_unit_test(robots_round_trip),
        cmocka_unit_test(robot_damage_is_refused),
        cmocka_unit_test(format_3_opens_without_robots),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* handpose.h - libhandpose: hand pose features from a back-of-hand camera.
 *
 * MANUAL
 * ======
 *
 * libhandpose turns one camera frame into the features the pose database is
 * searched with (Sugimura & Hoshino, J. Robotics and Mechatronics 29(5),
 * 2017): the hand's 64x64 silhouette, its contour, 1600 HLAC counts and the
 * ridge line (Hilditch thinning). C99, no dependencies, no malloc: the
 * caller owns every buffer and sizes it with the matching *_size() call.
 *
 * This header is the product: a frame's features (hp_features_extract),
 * the database (hp_db_open) and the settings it fixes (hp_params_for_db),
 * the pose (hp_pose_estimate), the operator's calibration
 * (hp_calibrate_*) and the sampler that applies it (hp_sampler_for_db).
 * handpose_stages.h declares the stages these are made of, one per source
 * file, each usable on its own (for tools and tests):
 *
 *   hp_binarize()          binarize.c   frame -> bit-packed mask
 *   hp_otsu_threshold()    otsu.c       Otsu's threshold of a histogram
 *   hp_label_hand()        label.c      keep the hand: largest region + edge regions
 *   hp_downscale()         downscale.c  region -> 64x64 silhouette
 *   hp_sample()            sampler.c    the silhouette through a sampler's fixed points
 *   hp_contour()           contour.c    boundary pixels of a 64x64 image
 *   hp_hlac()              hlac.c       25 HLAC patterns x 8x8 blocks
 *   hp_thin()              thin.c       Hilditch thinning -> ridge line
 *   hp_camera_project()    camera.c     OpenCV's pinhole and fisheye models
 *   hp_skin_model_fit()    skin_model.c the operator's learned skin
 *   hp_mask_majority()     majority.c   3x3 majority filter on a packed mask
 *   hp_search*()           search.c     the exact pruned search and its variants
 *   hp_parts_rank()        parts.c      the best entries per part of the hand
 *   hp_db_write()          db.c         a database from its entries
 *
 * The answer: hp_pose_estimate() (pose.c) gives a frame's 20 joint angles
 * from its features, the way the product does (tracked search, the 256
 * best, per-part ranking, kernel-weighted median), in one call; with
 * hp_pose_params.robot (hp_db_find_robot), also a robot hand's joints,
 * blended from the robot section db_tools retarget stored with the
 * database (hp_db_robot; docs/retargeting.md).
 *
 * The operator's calibration: hp_calibrate_begin(), _add() per frame of a
 * calibration recording and hp_calibrate_fit() (calibrate.c) give the
 * worn camera's mount correction and the skin under this light, in the
 * caller's workspace (docs/calibration.md).
 *
 * Typical use:
 *
 *   hp_config_check(HP_CONFIG_SIGNATURE);   once: the library's values are ours
 *   hp_db_open(&db, mapped_file, file_size, 0);
 *   hp_params p;  hp_params_default(&p);  hp_params_for_db(&p, &db.header);
 *   size_t n = hp_features_workspace_size(720, 480);
 *   void *ws = aligned buffer of n bytes (malloc is fine: done once);
 *   hp_frame f;
 *   hp_frame_init(&f, HP_FORMAT_YUYV, bytes, len, 720, 480, 1440);
 *   hp_features out;
 *   int st = hp_features_extract(&f, &p, ws, n, &out);
 *   if (st < 0) fprintf(stderr, "%s\n", hp_strerror(st));
 *
 * and for the pose, once, a workspace of hp_pose_workspace_size() bytes
 * set up by hp_pose_workspace_init(); then per frame, after HP_OK from
 * hp_features_extract:
 *
 *   hp_pose pose;
 *   st = hp_pose_estimate(&db, NULL, &out, pws, pws_size, &pose);
 *   if (st == HP_OK) use pose.joint_cdeg[0..19] (0.01 degree);
 *
 * Conventions
 * -----------
 * - Status: every function returning int returns HP_OK (0), a positive
 *   result status (HP_NO_HAND) or a negative HP_ERR_*; hp_strerror() names
 *   it. On error, outputs are left in an unspecified but safe state; inputs
 *   are never modified unless documented.
 * - Ownership: the library never keeps a pointer past the call that was
 *   given it, except hp_frame and hp_mask, which are views: they point at
 *   the caller's memory and are valid as long as that memory is.
 * - Bit-packed images: pixel x of row y is bit (x % 64) of word
 *   words[y * stride_words + x / 64], bit 0 being the least significant
 *   (leftmost pixel). Bits past the width in each row are zero; functions
 *   writing masks keep it so. Word buffers must be 8-byte aligned.
 * - 64x64 images (hp_bitmap64): row[y] bit x is pixel (x, y).
 * - Sizes are int and must be > 0; strides are in bytes (frames) or words
 *   (masks). Frames above HP_CONFIG_MAX_WIDTH x HP_CONFIG_MAX_HEIGHT are
 *   refused.
 * - Thread safety: no global state; calls on distinct buffers may run in
 *   parallel.
 */
#ifndef HANDPOSE_H
#define HANDPOSE_H

#include <stddef.h>
#include <stdint.h>

#include "hp_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Marks every public symbol (this header's and handpose_stages.h's): the
 * shared library is built with -fvisibility=hidden and exports these
 * alone. */
#if defined(__GNUC__) || defined(__clang__)
#define HP_API __attribute__((visibility("default")))
#else
#define HP_API
#endif

#define HP_VERSION_MAJOR 0
#define HP_VERSION_MINOR 1
#define HP_VERSION_PATCH 0

/* ---- status ------------------------------------------------------------ */

enum {
    HP_OK = 0,
    HP_NO_HAND = 1,          /* no region large enough to be a hand */
    HP_NO_MATCH = 2,         /* search: every database entry was dropped */
    HP_ERR_NULL = -1,        /* a required pointer is NULL */
    HP_ERR_SIZE = -2,        /* a width or height is zero, negative or odd where even is required */
    HP_ERR_STRIDE = -3,      /* a stride is smaller than a row */
    HP_ERR_TOO_LARGE = -4,   /* frame larger than HP_CONFIG_MAX_WIDTH/HEIGHT */
    HP_ERR_ALIGN = -5,       /* a buffer is not suitably aligned */
    HP_ERR_BUFFER = -6,      /* a buffer is smaller than required */
    HP_ERR_FORMAT = -7,      /* unknown pixel format, or method not valid for it */
    HP_ERR_PARAM = -8,       /* a parameter is out of its range */
    HP_ERR_DB_MAGIC = -9,    /* not a libhandpose database */
    HP_ERR_DB_VERSION = -10, /* database format version not supported */
    HP_ERR_DB_TRUNCATED = -11, /* database shorter than its header says */
    HP_ERR_DB_CORRUPT = -12, /* database header or sections inconsistent */
    HP_ERR_DB_CRC = -13,     /* database checksum mismatch */
    HP_ERR_RECORDING = -14,  /* a calibration recording that cannot be fitted: the reason says what to redo */
    HP_ERR_CONFIG = -15,     /* a program compiled against other hp_config.h values than its library */
    HP_ERR_DB_SETTINGS = -16 /* feature settings that contradict the database's (hp_params_check_db) */
};

/* A static, human-readable sentence for a status code (never NULL). */
HP_API const char *hp_strerror(int status);

/* HP_OK when the library was built with the compile-time values
 * (hp_config.h) of the program calling it, else HP_ERR_CONFIG. Pass
 * HP_CONFIG_SIGNATURE; call it once, first: sizes such as HP_SEARCH_MAX_K
 * are compiled into both sides. */
HP_API int hp_config_check(unsigned long signature);

/* ---- frames (frame.c) -------------------------------------------------- */

typedef enum hp_format {
    HP_FORMAT_GREY = 1,      /* 8 bits per pixel, luma */
    HP_FORMAT_RGB24 = 2,     /* 3 bytes per pixel: R, G, B */
    HP_FORMAT_YUYV = 3       /* V4L2 YUYV: Y0 Cb Y1 Cr per pixel pair */
} hp_format;

/* A read-only view on a frame. Pixel (x, y) starts at
 * data + y * stride + x * bytes_per_pixel (YUYV: 2 bytes per pixel, pairs). */
typedef struct hp_frame {
    const uint8_t *data;
    size_t size;             /* bytes available at data */
    int width, height;
    int stride;              /* bytes from one row to the next */
    hp_format format;
} hp_frame;

/* Fill *f after checking every argument: data and f non-NULL, format known,
 * 0 < width <= HP_CONFIG_MAX_WIDTH, 0 < height <= HP_CONFIG_MAX_HEIGHT,
 * width even for YUYV, stride >= width * bytes per pixel, and
 * size >= stride * (height - 1) + row bytes. f keeps pointing at data;
 * the caller keeps data alive while f is used. */
HP_API int hp_frame_init(hp_frame *f, hp_format format, const void *data, size_t size,
                         int width, int height, int stride);

/* ---- bit-packed masks (mask.c) ----------------------------------------- */

typedef struct hp_mask {
    uint64_t *words;         /* caller-owned, 8-byte aligned */
    int width, height;
    int stride_words;        /* words from one row to the next */
} hp_mask;

/* ---- binarization (binarize.c, otsu.c) --------------------------------- */

typedef enum hp_binarize_method {
    HP_BINARIZE_AUTO = 0,    /* skin for RGB24 and YUYV, Otsu for GREY */
    HP_BINARIZE_SKIN = 1,    /* YCbCr box classifier (colour frames only) */
    HP_BINARIZE_OTSU = 2,    /* luma > Otsu's threshold */
    HP_BINARIZE_FIXED = 3,   /* luma > a fixed threshold */
    HP_BINARIZE_LEARNED = 4  /* the operator's learned skin table (params.lut; colour frames only) */
} hp_binarize_method;

/* Skin ranges, inclusive, in 8-bit YCbCr. RGB24 is converted with the
 * BT.601 full-range (JFIF) equations; YUYV bytes are used as they are. */
typedef struct hp_skin_range {
    uint8_t y_min, y_max;
    uint8_t cb_min, cb_max;
    uint8_t cr_min, cr_max;
} hp_skin_range;

struct hp_skin_lut;

typedef struct hp_binarize_params {
    hp_binarize_method method;
    int threshold;           /* HP_BINARIZE_FIXED: 0..255, foreground is luma > threshold */
    int invert;              /* OTSU / FIXED: nonzero makes luma <= threshold foreground */
    hp_skin_range skin;
    const struct hp_skin_lut *lut; /* HP_BINARIZE_LEARNED: the caller's table (hp_skin_lut_compile),
                                      read while hp_binarize runs */
} hp_binarize_params;

/* ---- the learned skin model (skin_model.c, docs/binarize.md) ------------
 *
 * Two histograms, hand and background, over chromaticity (r, g = 32 R / (R
 * + G + B), 32 G / (R + G + B); 32 x 32 cells) in three brightness bands
 * (dark, lit, a channel clipped), counted from pixels whose class
 * the calibration knows; a cell is hand when its share of the hand's
 * samples exceeds its share of the background's. Every pixel is seen as
 * the centre of its 32 x 32 x 32 cell (the top five bits of each channel),
 * in the fit as in the table, so the table is the model exactly. */
#define HP_SKIN_CHROMA 32
#define HP_SKIN_BANDS 3
#define HP_SKIN_LUT_CELLS 32768      /* 32 x 32 x 32 cells of the top five bits of three channels */

typedef struct hp_skin_counts {     /* the fit's histograms: 32 KB, the caller's */
    uint32_t n[2][HP_SKIN_BANDS][HP_SKIN_CHROMA * HP_SKIN_CHROMA]; /* [0] background, [1] hand */
} hp_skin_counts;

typedef struct hp_skin_model {      /* 384 bytes: bit c of hand[band]: that cell is hand */
    uint64_t hand[HP_SKIN_BANDS][HP_SKIN_CHROMA * HP_SKIN_CHROMA / 64];
} hp_skin_model;

typedef struct hp_skin_fit {        /* how well the model tells the fit's own samples apart */
    uint64_t hand_samples, background_samples;
    uint32_t hand_kept_permille;     /* hand samples the model calls hand */
    uint32_t background_rejected_permille; /* background samples it calls background */
} hp_skin_fit;

typedef struct hp_skin_lut {        /* the model compiled: a bit per cell, 4 KB per format (the L1 cache
                                       keeps it); cell (a, b, c) is bit c >> 3 of word (a >> 3) << 5 | b >> 3 */
    uint32_t rgb[HP_SKIN_LUT_CELLS / 32]; /* RGB24: a = R, b = G, c = B */
    uint32_t yuv[HP_SKIN_LUT_CELLS / 32]; /* YUYV: a = Cb, b = Cr of the pair, c = the pixel's Y */
    uint8_t rgb_any[HP_SKIN_LUT_CELLS / 32 / 8]; /* bit w & 7 of byte w >> 3: word w of rgb is not 0 */
    uint8_t yuv_any[HP_SKIN_LUT_CELLS / 32 / 8]; /* the same of yuv (the vector kernels' first test) */
} hp_skin_lut;

/* Both tables of the model, once (32,768 evaluations each); binarizing
 * with HP_BINARIZE_LEARNED and params.lut = lut is then one lookup per
 * pixel and gives hp_skin_model_classify for every pixel. */
HP_API int hp_skin_lut_compile(hp_skin_lut *lut, const hp_skin_model *m);

/* ---- labeling (label.c) ------------------------------------------------ */

typedef struct hp_region {
    int x, y, width, height; /* bounding box */
    int area;                /* pixels */
    int first_x, first_y;    /* its first pixel in raster order */
} hp_region;

/* ---- 64x64 images, downscale (downscale.c) ----------------------------- */

#define HP_SIL_SIZE 64

typedef struct hp_bitmap64 {
    uint64_t row[HP_SIL_SIZE];   /* row[y] bit x = pixel (x, y) */
} hp_bitmap64;

typedef struct hp_rect {
    int x, y, width, height;
} hp_rect;

typedef enum hp_norm_mode {
    HP_NORM_STRETCH = 0,     /* the region's box stretched to 64x64 (the paper's) */
    HP_NORM_SQUARE = 1,      /* a square around the box's centre, aspect kept */
    HP_NORM_FIXED = 2        /* a fixed rectangle of the frame (default: all of it) */
} hp_norm_mode;

/* ---- camera models (camera.c) ----------------------------------------- */

/* docs/hand-model.md, "Other cameras": OpenCV's models, coefficient
 * order and pixel convention (integer values at pixel centres). Camera
 * coordinates: x image right, y image down, z along the optical axis. */
typedef enum hp_camera_model {
    HP_CAMERA_PINHOLE = 0,   /* ROS plumb_bob, OpenCV calibrateCamera: k1, k2, p1, p2, k3 */
    HP_CAMERA_FISHEYE = 1    /* ROS equidistant, OpenCV cv2.fisheye (Kannala-Brandt): k1, k2, k3, k4 */
} hp_camera_model;

#define HP_CAMERA_COEFFS 5
#define HP_CAMERA_PINHOLE_COEFFS 5   /* k1, k2, p1, p2, k3 */
#define HP_CAMERA_FISHEYE_COEFFS 4   /* k1, k2, k3, k4 */

/* The spec's camera, database and search (docs/hand-model.md), defined
 * here once for C; db_tools/spec.py defines them for Python, and
 * tests/python/test_spec.py checks that the two agree. */
#define HP_SPEC_WIDTH 720            /* frames, pixels */
#define HP_SPEC_HEIGHT 480
#define HP_SPEC_HFOV_DEG 90          /* across the width: fx = fy = (width / 2) / tan(45 deg) */
#define HP_SPEC_DB_ENTRIES 20448     /* the paper's database size, the default database's */
#define HP_SPEC_C_Q16 16384          /* C = 0.25: th1 = C * A_in */
#define HP_SPEC_C1_Q24 33554         /* C1 = 0.002: th2 = C1 * A^2 + C2 * A */
#define HP_SPEC_C2_Q24 503316        /* C2 = 0.03 */
#define HP_SPEC_C3_Q8 204800         /* C3 = 800: E = D + C3 * P1 + C4 * P2 */
#define HP_SPEC_C4_Q8 204800         /* C4 = 800 */

typedef struct hp_camera {
    hp_camera_model model;
    int width, height;           /* the frames it gives, pixels */
    double fx, fy, cx, cy;       /* the camera matrix */
    double k[HP_CAMERA_COEFFS];  /* distortion in OpenCV's order; fisheye: k[0..3], k[4] = 0 */
} hp_camera;

/* The spec's camera (the default database's): pinhole, 720 x 480, 90 deg
 * horizontal field of view (fx = fy = 360), principal point at the image
 * centre (359.5, 239.5), no distortion. */
HP_API void hp_camera_default(hp_camera *c);

/* HP_OK, or why c is not a usable camera: HP_ERR_FORMAT (model),
 * HP_ERR_SIZE / HP_ERR_TOO_LARGE (frame size), HP_ERR_PARAM (a focal
 * length not positive, a value not finite or absurd, a fifth fisheye
 * coefficient). */
HP_API int hp_camera_check(const hp_camera *c);

/* ---- the sampler (sampler.c) ------------------------------------------- */

/* The 64x64 silhouette as fixed points of the camera's frame: silhouette
 * pixel (i, j), k = 64 j + i, reads frame pixel (x[k], y[k]); -1, -1 reads
 * background (the point is outside the camera's frame). With it
 * hp_features_extract reads another camera, or a camera worn turned, as
 * the database's camera would have seen the hand (docs/calibration.md). */
#define HP_SAMPLER_POINTS (HP_SIL_SIZE * HP_SIL_SIZE)

typedef struct hp_sampler {
    int width, height;               /* the frames it reads */
    int16_t x[HP_SAMPLER_POINTS];
    int16_t y[HP_SAMPLER_POINTS];
} hp_sampler;

/* How a worn camera sits against the spec's nominal mount, degrees, in the
 * spec's order ("Mount correction"): yaw about the hand's +z (positive
 * towards the thumb side), then pitch about the resulting image right
 * (positive looks further down), then roll about the resulting optical
 * axis. */
typedef struct hp_mount_correction {
    double yaw, pitch, roll;
} hp_mount_correction;

/* ---- HLAC (hlac.c) ----------------------------------------------------- */

#define HP_HLAC_PATTERNS 25
#define HP_HLAC_BLOCKS 8          /* blocks per side, 8x8 pixels each */
#define HP_HLAC_SIZE (HP_HLAC_BLOCKS * HP_HLAC_BLOCKS * HP_HLAC_PATTERNS)

/* ---- the whole chain (features.c) -------------------------------------- */

typedef struct hp_params {
    hp_binarize_params binarize;
    hp_norm_mode norm;
    hp_rect fixed_rect;      /* HP_NORM_FIXED; zero size = whole frame */
    int min_area;            /* smallest hand region, pixels */
    int edge_min_area;       /* hp_label_hand: keep edge regions of this many pixels too; 0 = largest only */
    const struct hp_sampler *sampler; /* not NULL: the silhouette read through this table (hp_sample)
                                         instead of norm and fixed_rect; the caller keeps it alive */
    int majority;            /* nonzero: hp_mask_majority on the binarized frame before labeling */
} hp_params;

/* Defaults: hp_binarize_params_default(), HP_NORM_FIXED over the whole
 * frame, min_area HP_CONFIG_MIN_HAND_AREA, edge_min_area
 * HP_CONFIG_EDGE_REGION_AREA, no sampler. */
HP_API void hp_params_default(hp_params *p);

struct hp_db_header;

/* The settings a database's entries were made with, from its header h
 * (hp_db.header, or hp_db_read_header's), into *p: norm, fixed_rect and
 * edge_min_area. The rest of *p is left as it is (hp_params_default
 * first). A program copies none of them itself. HP_OK, HP_ERR_NULL,
 * HP_ERR_PARAM for a header hp_db_read_header would refuse. */
HP_API int hp_params_for_db(hp_params *p, const struct hp_db_header *h);

/* HP_OK when p makes features the way database h's were made (with a
 * sampler, its edge_min_area alone: norm and fixed_rect are not used),
 * else HP_ERR_DB_SETTINGS and one sentence in why (why_size bytes,
 * NUL-terminated; NULL if why_size is 0) naming the setting and both
 * values, e.g. "edge_min_area: the settings' 0 pixels, the database's
 * 1000". For programs that take settings from their user. */
HP_API int hp_params_check_db(const hp_params *p, const struct hp_db_header *h, char *why, size_t why_size);

typedef struct hp_features {
    hp_bitmap64 silhouette;  /* the hand, 64x64 */
    hp_bitmap64 contour;     /* its boundary */
    hp_bitmap64 ridge;       /* its Hilditch ridge line */
    int ridge_area;          /* pixels of ridge */
    uint8_t hlac[HP_HLAC_SIZE];
    hp_region hand;          /* the largest region in frame coordinates */
    hp_rect source;          /* frame rectangle mapped to the silhouette */
    int threshold;           /* luma threshold used, -1 for skin */
} hp_features;

/* Workspace bytes for hp_features_extract() on width x height frames;
 * 0 if the size is invalid. */
HP_API size_t hp_features_workspace_size(int width, int height);

/* Frame -> features. Returns HP_OK, HP_NO_HAND (largest region below
 * p->min_area: out->hand is filled, the bitmaps and HLAC are zero) or an
 * error. p NULL means defaults. workspace: caller-owned, 8-byte aligned,
 * hp_features_workspace_size(f->width, f->height) bytes; it holds no state
 * between calls. */
HP_API int hp_features_extract(const hp_frame *f, const hp_params *p, void *workspace,
                               size_t workspace_size, hp_features *out);

/* ---- the hand database (db.c, docs/db-format.md) ----------------------- */

#define HP_JOINTS 20
#define HP_DB_VERSION 5               /* 4 (no edge_min_area), 3 (no robots) and 2 (also rendered for the
                                         spec's camera) still open */
#define HP_DB_EDGE_MIN_AREA_V4 1000   /* the edge-region area of formats 2-4's features */
#define HP_DB_HEADER_SIZE 2048
#define HP_DB_ALIGN 64                /* every section starts at a multiple */
#define HP_DB_NAME_LEN 24             /* joint name field, NUL-padded */
#define HP_DB_TEXT_LEN 1024           /* description field, NUL-padded */
#define HP_DB_MAX_ENTRIES 16777216u   /* 2^24 */

/* Joint names, in the order of docs/hand-model.md. */
HP_API extern const char *const hp_joint_names[HP_JOINTS];

/* Parts of the hand a camera fixed to it sees in their own regions of the
 * image: thumb (joints 0-3), index (4-7), middle (8-11), ring (12-15),
 * little (16-19). */
#define HP_PARTS 5
#define HP_DB_FLAG_PARTS 1u /* the header holds a region per part (hp_parts_rank) */

/* The header, decoded. Search constants are fixed point, the format in
 * the name: th1 = C * A_in, th2 = C1 * A^2 + C2 * A, E = D + C3 * P1 + C4 * P2. */
typedef struct hp_db_header {
    uint32_t version;
    uint32_t entry_count;
    uint32_t joint_count;
    uint32_t norm_mode;          /* hp_norm_mode the features were made with */
    hp_rect fixed_rect;          /* HP_NORM_FIXED rectangle, zero size = whole frame */
    uint32_t edge_min_area;      /* hp_params.edge_min_area they were made with (format 5; before:
                                    HP_DB_EDGE_MIN_AREA_V4, what every earlier database was made with) */
    uint32_t frame_width, frame_height; /* frames the database was rendered at */
    uint32_t c_q16;              /* C, default 0.25 = 16384 */
    uint32_t c1_q24;             /* C1, default 0.002 -> 33554 */
    uint32_t c2_q24;             /* C2, default 0.03 -> 503316 */
    uint32_t c3_q8, c4_q8;       /* C3, C4, default 800 -> 204800 */
    uint8_t build_id[16];
    uint32_t flags;              /* HP_DB_FLAG_* */
    uint64_t part_blocks[HP_PARTS]; /* HP_DB_FLAG_PARTS: bit b = 8x8 block b is in the part's region */
    char joint_names[HP_JOINTS][HP_DB_NAME_LEN];
    char description[HP_DB_TEXT_LEN]; /* hand shapes and camera mounts, text */
    hp_camera camera;            /* the camera the entries were rendered through (its size is
                                    frame_width x frame_height); format 2: hp_db_spec_camera */
    hp_mount_correction mount;   /* the mount, against the spec's nominal, they were rendered at
                                    (a personal database's; format 2 and the default: none) */
    uint32_t data_crc32;         /* of every byte after the header */
    uint64_t file_size;
    uint32_t robot_count;        /* robot sections (format 4; 0 before), at most HP_DB_MAX_ROBOTS */
    uint64_t robots_offset, robots_size; /* where they are in the file (0, 0 without) */
} hp_db_header;

/* A validated database: pointers into the caller's memory (the mapped file
 * or a const array), which must stay valid and unchanged while it is used.
 * Sections in structure-of-arrays order, entry i at index i. */
typedef struct hp_db {
    hp_db_header header;
    uint32_t count;
    const uint16_t *area;        /* ridge pixels, count */
    const uint16_t *th2;         /* floor(C1 A^2 + C2 A), count */
    const uint64_t *sil_blocks;  /* bit b: block b of the silhouette has a pixel, count */
    const uint64_t *ridge_blocks;/* the same for the ridge, count */
    const uint64_t *sil_cells;   /* 4x4-pixel cells: bit c (c = cy * 16 + cx) of word c / 64, count x 4 */
    const uint64_t *ridge_cells; /* the same for the ridge, count x 4 */
    const uint16_t *block_sums;  /* HLAC sums per block and order (pattern 0, 1..4, 5..24), count x 64 x 3 */
    const uint64_t *silhouettes; /* count x 64 words */
    const uint64_t *ridges;      /* count x 64 words */
    const uint8_t *hlac;         /* count x 1600 */
    const int16_t *joints;       /* count x 20, 0.01 degree */
    const uint16_t *weights;     /* poses behind each entry (>= 1): its joints are their mean, count */
    const void *internal[2];     /* the library's (hp_db_open fills them; zero in a hand-filled
                                    hp_db): not to be read or written */
} hp_db;

#define HP_DB_TRUSTED 1u  /* skip the CRC and the derived-section checks (a verified flash image) */

/* Validate the database at data (size bytes, 8-byte aligned; 64 is best)
 * and fill *db. Always checked: magic, version, header CRC and fields,
 * joint names, every section's offset, size and alignment inside size.
 * Unless HP_DB_TRUSTED: the data CRC, that every derived section (areas,
 * th2, block sums and masks) agrees with the primary data, so an accepted
 * database always searches exactly, and that every weight is at least 1.
 * Always: a part table present exactly when HP_DB_FLAG_PARTS says so. Nothing is read outside
 * [data, data + size). */
HP_API int hp_db_open(hp_db *db, const void *data, size_t size, unsigned flags);

/* What a full check of a database found good: its size, header CRC and
 * data CRC. Made where the full check ran (db_tools check --record, at
 * image build time) and kept where only the image's maker writes
 * (docs/db-format.md, "A record of a full check", says how the programs
 * decide). */
typedef struct hp_db_check_record {
    uint64_t file_size;
    uint32_t header_crc32;
    uint32_t data_crc32;
} hp_db_check_record;

/* hp_db_open without HP_DB_TRUSTED, except that when *rec names these
 * bytes - the data CRC computed now matches the header's, and the size,
 * header CRC and data CRC match the record - the derived-section checks,
 * which the record's full check made, are not made again: opening then
 * costs the CRC alone. A record of other bytes changes nothing (the full
 * checks run). HP_ERR_NULL for a NULL rec. The caller owns rec. */
HP_API int hp_db_open_checked(hp_db *db, const void *data, size_t size, const hp_db_check_record *rec);

/* Decode and check only the header (the first HP_DB_HEADER_SIZE bytes). */
HP_API int hp_db_read_header(const void *data, size_t size, hp_db_header *h);

/* The sampler (sampler.c) for frames of camera cam worn at mount c (NULL:
 * the nominal one; against the spec's nominal mount, as a profile records
 * it) to look like database h's frames: its camera (h->camera) at its
 * mount (h->mount), over its view. A personal database rendered for cam
 * at c gets (up to rounding) the identity. HP_ERR_FORMAT for a database
 * not of the fixed normalization (its silhouettes are not fixed points of
 * the frame); otherwise as hp_sampler_make. Reads h only while it runs. */
HP_API int hp_sampler_for_db(hp_sampler *s, const hp_db_header *h, const hp_camera *cam, const hp_mount_correction *c);

/* The same for a left hand. The spec's left hand is the mirror image of a
 * right hand with the same angles, so a left hand's frame, mirrored, is a
 * right hand's: the table is made for the mirrored camera (principal point
 * cx -> width - 1 - cx, tangential p2 -> -p2; a fisheye is symmetric) at
 * correction c, then every point's x is mirrored (width - 1 - x). The
 * right-handed database then answers a left hand's frames with its
 * angles; reading through the table costs what any table costs, nothing
 * more per frame. c is the mirror image's correction (as a right hand's:
 * yaw towards the thumb positive), as a left hand's calibration fits it.
 * cam NULL: the database's own camera at its nominal mount, the points
 * hp_downscale reads of its fixed rectangle (hp_sampler_identity), so
 * exactly the right hand's silhouette of the mirrored frame. Errors as
 * hp_sampler_for_db. */
HP_API int hp_sampler_for_left_hand(hp_sampler *s, const hp_db_header *h, const hp_camera *cam,
                                    const hp_mount_correction *c);

/* Primary data of a database to write. */
typedef struct hp_db_source {
    uint32_t count;
    const hp_bitmap64 *silhouettes;  /* count */
    const hp_bitmap64 *ridges;       /* count */
    const uint8_t *hlac;             /* count x 1600, each <= 64 */
    const int16_t *joints;           /* count x 20, 0.01 degree */
    const uint16_t *weights;         /* count, each >= 1: poses merged into the entry; NULL = all 1 */
} hp_db_source;

/* ---- robot hands (db.c, docs/retargeting.md) ----------------------------
 *
 * A database may carry, per robot hand, every entry's pose retargeted to
 * that robot's joints (db_tools retarget, at build time): hp_pose_estimate
 * then answers in the robot's joints too (hp_pose_params.robot) by
 * blending them exactly as it blends the human angles, so optimisation
 * quality costs the frame nothing but the blend. Revolute joints, 0.01
 * degree, in the URDF's order. */

#define HP_DB_MAX_ROBOTS 16
#define HP_ROBOT_MAX_JOINTS 64
#define HP_ROBOT_NAME_LEN 32          /* robot and joint name fields, NUL-padded */
#define HP_ROBOT_TEXT_LEN 256         /* how the joints were made, NUL-padded UTF-8 */
#define HP_ROBOT_WHOLE_HAND 255       /* a joint no one finger moves (a wrist): the whole hand's blend */

/* One robot of a database: pointers into the database's memory. */
typedef struct hp_robot {
    const char *name;
    const char *description;           /* the URDF, the retargeting and its settings */
    int joints;                        /* 1..HP_ROBOT_MAX_JOINTS */
    const char *joint_names[HP_ROBOT_MAX_JOINTS];
    int16_t lower_cdeg[HP_ROBOT_MAX_JOINTS], upper_cdeg[HP_ROBOT_MAX_JOINTS]; /* the URDF's limits */
    uint8_t part[HP_ROBOT_MAX_JOINTS]; /* the part of the hand (0 thumb .. 4 little) whose blend it
                                          takes, or HP_ROBOT_WHOLE_HAND */
    const int16_t *values;             /* entry i's joint j: values[i * joints + j], 0.01 degree,
                                          within its limits */
} hp_robot;

/* Robot index (0..header.robot_count-1) of db, as hp_db_open validated it,
 * into *out. HP_OK, HP_ERR_NULL, HP_ERR_PARAM for an index out of range.
 * *out points into the database's memory; the caller owns *out. */
HP_API int hp_db_robot(const hp_db *db, int index, hp_robot *out);

/* The index of the robot named name in db, or HP_ERR_PARAM when it has
 * none of that name (HP_ERR_NULL for a NULL pointer). */
HP_API int hp_db_find_robot(const hp_db *db, const char *name);

/* ---- search (search.c, docs/search.md) --------------------------------- */

typedef struct hp_match {
    int32_t index;               /* best entry, -1 if none */
    uint64_t e_q8;               /* its E in Q8 */
    uint32_t p1, p2;             /* its P1 and P2 */
    int32_t runner_up;           /* second best entry, -1 if none */
    uint64_t runner_up_e_q8;     /* its E: a confidence measure */
    uint32_t dropped_p1;         /* entries known to fail P1 <= th1 */
    uint32_t dropped_p2;         /* entries known to fail P2 <= th2 */
    uint32_t pruned;             /* entries whose lower bound could not beat the runner-up */
    uint32_t evaluated;          /* entries whose E was computed in full */
    uint32_t reached[5];         /* hp_search: entries reaching each bound after the first
                                    (block masks in full, cell masks, block sums, exact
                                    P1/P2, HLAC distance); docs/search.md */
    uint32_t work;               /* the budget's units the search spent (docs/search.md, "The budget") */
    uint32_t scanned;            /* how far it got: the entries its index-order scan ruled on (every
                                    entry, count, unless cut) */
    int cut;                     /* 1: the budget ran out before every entry was ruled on; the answer
                                    is exact over the seeds and the first scanned entries only */
} hp_match;

/* The most entries a search keeps (hp_pose_params.k, .candidates). */
#define HP_SEARCH_MAX_K HP_CONFIG_SEARCH_MAX_K

/* ---- the pose (pose.c) ------------------------------------------------- */

typedef enum hp_pose_blend {
    HP_POSE_MEDIAN = 0,      /* weighted median, each entry weighing its poses times a kernel of its score */
    HP_POSE_MEAN = 1         /* mean weighted by the poses alone (the earlier estimate, for comparison) */
} hp_pose_blend;

/* How hp_pose_estimate answers; hp_pose_params_default() gives the
 * product's. */
typedef struct hp_pose_params {
    int k;                   /* entries blended, 1..HP_SEARCH_MAX_K (default HP_CONFIG_POSE_K) */
    int parts;               /* 1: per part (hp_parts_rank), 0: the whole hand, -1: per part when the
                                database has a part table (default) */
    int candidates;          /* per part: the search's best ranked again, 1..HP_SEARCH_MAX_K
                                (default HP_CONFIG_PARTS_CANDIDATES) */
    uint32_t parts_mix_q8;   /* the whole hand's share of a part's score, 0..256 (default HP_CONFIG_PARTS_OTHERS_Q8) */
    hp_pose_blend blend;     /* default HP_POSE_MEDIAN */
    int track;               /* 1 (default): each search seeded with the previous frame's list
                                (hp_search_seeded_k), which makes it faster and never changes its
                                answer; 0: independent frames */
    int paper;               /* 1: the paper's rule, the best entry's angles alone (k, parts,
                                candidates, parts_mix and blend are not used); default 0 */
    int robot;               /* -1 (default): the human angles only; else also the joints of the
                                database's robot of this index (hp_db_find_robot), each blended from
                                the same entries and weights as the human joints of its part */
    uint32_t budget;         /* the search's work a frame at most, in its units (hp_search_seeded_k;
                                docs/search.md, "The budget"); a frame that needs more is answered
                                from what was searched, with match.cut set. 0: no bound. Default
                                HP_CONFIG_POSE_BUDGET */
} hp_pose_params;

/* The product's settings: k HP_CONFIG_POSE_K, parts -1, candidates
 * HP_CONFIG_PARTS_CANDIDATES, parts_mix_q8 HP_CONFIG_PARTS_OTHERS_Q8,
 * HP_POSE_MEDIAN, tracking on, paper 0, robot -1, budget HP_CONFIG_POSE_BUDGET. */
HP_API void hp_pose_params_default(hp_pose_params *p);

/* Check p against db: HP_OK, HP_ERR_NULL, or HP_ERR_PARAM for a value out
 * of its range, parts = 1 on a database without a part table or a robot
 * index the database has not. *parts,
 * if not NULL, receives whether the answer will be per part. For programs
 * that check their settings before the first frame; hp_pose_estimate
 * checks them again on every call. */
HP_API int hp_pose_params_check(const hp_pose_params *p, const hp_db *db, int *parts);

/* Why hp_pose_params_check refuses p on db: one static sentence naming
 * the setting, or NULL when it accepts them. For the programs' messages. */
HP_API const char *hp_pose_params_reason(const hp_pose_params *p, const hp_db *db);

typedef struct hp_pose {
    int32_t joint_cdeg[HP_JOINTS];  /* the answer, 0.01 degree, hp_joint_names order */
    int32_t spread_cdeg[HP_JOINTS]; /* per joint, the weighted mean distance of the blended entries
                                       from the answer, 0.01 degree: how little the view says of it */
    int entries;                    /* entries blended (per part: the fewest of any part) */
    hp_match match;                 /* the whole hand's search: best entry (the paper's answer), its E,
                                       the runner-up */
    int robot_joints;               /* with hp_pose_params.robot: the robot's joint count, else 0 */
    int32_t robot_cdeg[HP_ROBOT_MAX_JOINTS];   /* its joints, 0.01 degree, in its order */
    int32_t robot_spread_cdeg[HP_ROBOT_MAX_JOINTS]; /* their spreads, as spread_cdeg */
} hp_pose;

/* Bytes of the workspace hp_pose_estimate keeps its state (the previous
 * frame's list, the next search's seeds) and lists in: 116 bytes per
 * HP_SEARCH_MAX_K and 8 (29,704 bytes at 256). */
HP_API size_t hp_pose_workspace_size(void);

/* Set up a workspace (caller-owned, 8-byte aligned, at least
 * hp_pose_workspace_size() bytes) before its first frame, and again
 * whenever the video starts over. */
HP_API int hp_pose_workspace_init(void *workspace, size_t size);

/* A frame's pose from its features (HP_OK from hp_features_extract), as
 * p says (NULL: the product's defaults), on database db. workspace keeps
 * the previous frame's best between calls: one workspace per video
 * stream. The library keeps no pointer to db, p, ft or out; the
 * workspace is the caller's and holds no pointer either. Returns HP_OK,
 * HP_NO_MATCH (every entry dropped: *out zero, match.index -1),
 * HP_ERR_NULL, HP_ERR_ALIGN / HP_ERR_BUFFER for the workspace, HP_ERR_PARAM
 * for a workspace hp_pose_workspace_init() did not set up or settings
 * hp_pose_params_check() refuses, or the search's error for bad features.
 * Allocates nothing: about 7.5 KiB of stack (the search's). */
HP_API int hp_pose_estimate(const hp_db *db, const hp_pose_params *p, const hp_features *ft, void *workspace,
                            size_t workspace_size, hp_pose *out);

/* ---- the operator's calibration (calibrate.c, docs/calibration.md) ------ */

#define HP_CALIBRATE_MAX_FRAMES 1800 /* a minute at 30 fps: a calibration recording takes a few seconds */
#define HP_CALIBRATE_KEEP_FRAMES 48  /* the first frames' pixels are kept: the still flat hand's, for the skin */
#define HP_CALIBRATE_NO_SKIN 1u      /* hp_calibrate_fit: the mount correction alone */
#define HP_CALIBRATE_MAX_VIEWS 512   /* the database's flat-hand views a fit reads at most (db_tools build refuses an
                                        atlas of more; its default holds 308): the first in entry order */

typedef struct hp_calibration {
    hp_mount_correction mount;       /* the fitted correction (hp_sampler_for_db takes it) */
    int has_skin;                    /* skin and skin_fit learned from the still flat hand */
    hp_skin_model skin;
    hp_skin_fit skin_fit;
    const char *skin_note;           /* a colour recording without a learned skin: why (a static sentence; the
                                        correction stands), else NULL */
    int segmentation;                /* which segmentation it was fitted on: 0 the given binarization, 1 luma
                                        above Otsu's level, 2 below it, 3 a colour model from the flat hand */
    double residual;                 /* share of the still hand's pixels differing from the database's flat
                                        hand at the fit */
    double residual_uncorrected;     /* the same without a correction */
    int first_frame, frames;         /* the still flat-hand frames: the first's index and how many */
    int references;                  /* the database's flat-hand entries compared with */
    const char *edge;                /* the frame's edge the flat hand reaches ("left", "right", "top"; static),
                                        or NULL: fitted on what is in view */
    int32_t hand_entry;              /* the database's flat hand (its atlas) nearest the still hand at the fit,
                                        or -1: the operator's hand as far as the atlas tells */
    uint8_t database[16];            /* the build id of the database fitted against */
} hp_calibration;

/* Bytes of the workspace a calibration recording of up to max_frames
 * frames of this size and format is kept in (every frame's masks, the
 * first HP_CALIBRATE_KEEP_FRAMES frames' pixels, the fit's tables): about
 * width * height / 2 bytes a frame plus width * height * bytes per pixel
 * per kept frame (16 MB for 90 frames of 720 x 480 YUYV). 0 for a size,
 * format or max_frames (1..HP_CALIBRATE_MAX_FRAMES) that is not valid. */
HP_API size_t hp_calibrate_workspace_size(int width, int height, hp_format format, int max_frames);

/* Start a recording in workspace (caller-owned, 8-byte aligned, at least
 * hp_calibrate_workspace_size(cam->width, cam->height, format,
 * max_frames) bytes) for frames of camera cam (its size) in this format.
 * The workspace holds the recording until the caller reuses it (begin
 * again to start over); it holds no pointer, so it may be moved between
 * calls. HP_OK, HP_ERR_NULL, HP_ERR_ALIGN, HP_ERR_BUFFER, HP_ERR_FORMAT,
 * HP_ERR_PARAM (max_frames) or hp_camera_check's status. */
HP_API int hp_calibrate_begin(void *workspace, size_t size, const hp_camera *cam, hp_format format, int max_frames);

/* Add frame f to the recording: its hand's mask under p's binarization
 * (p NULL: hp_params_default; p->sampler is not used; its skin table, for
 * HP_BINARIZE_LEARNED, is read during the call), under luma above and
 * below Otsu's level, after hp_mask_majority when p->majority, each
 * labelled by hp_label_hand with p->edge_min_area; its pixels too while
 * fewer than HP_CALIBRATE_KEEP_FRAMES are kept. HP_OK, HP_ERR_SIZE (not
 * the camera's size), HP_ERR_FORMAT (not the recording's format),
 * HP_ERR_BUFFER (max_frames already added: the frame is not), HP_ERR_PARAM
 * (a workspace hp_calibrate_begin did not set up), or the frame's or the
 * stages' error (the frame is not added). */
HP_API int hp_calibrate_add(void *workspace, size_t size, const hp_params *p, const hp_frame *f);

/* Frames in the recording so far (>= 0), or HP_ERR_NULL / HP_ERR_ALIGN /
 * HP_ERR_PARAM for a workspace hp_calibrate_begin did not set up. */
HP_API int hp_calibrate_frames(const void *workspace, size_t size);

/* The calibration from the recording, on database db (of the fixed
 * normalization, with the calibration flat hands db_tools renders): the
 * mount correction fitted on the still flat hand against the database's
 * flat hands on four segmentations, then (unless flags has
 * HP_CALIBRATE_NO_SKIN) the skin under this light from the still frames'
 * pixels. HP_OK with *out filled (out->skin_note when a colour recording
 * gave no skin), or HP_ERR_RECORDING with one sentence in why (why_size
 * bytes, NUL-terminated; may be NULL if why_size is 0) saying what to
 * redo: no still flat hand, still frames that are no flat hand in view (or
 * a camera turned on its strap), another pose held still, a hand and
 * background alike in colour, no frame with a hand. A hand of another
 * shape than the database's, and one reaching out of the view at an edge,
 * are fitted on what is in view (out->edge says which edge), never
 * refused. HP_ERR_NULL, HP_ERR_PARAM (unknown flags, a database without
 * entries, a workspace hp_calibrate_begin did not set up). The library
 * keeps no pointer to db, out or why. Allocates nothing; the workspace
 * keeps the recording (fit again, or add more frames and fit again). About
 * 1 s for 90 frames on a desktop core. */
HP_API int hp_calibrate_fit(void *workspace, size_t size, const hp_db *db, unsigned flags, hp_calibration *out, char *why,
                            size_t why_size);

#ifdef __cplusplus
}
#endif

#endif /* HANDPOSE_H */

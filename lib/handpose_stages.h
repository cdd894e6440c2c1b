/* handpose_stages.h - libhandpose's stages, one by one, for tools and tests.
 *
 * handpose.h is the product: a frame's features, the database, the pose
 * and the calibration, in a call each. This header adds every stage those
 * calls are made of (binarize, label, downscale, sample, contour, HLAC,
 * thinning, the search and its variants, the per-part ranking, the skin
 * model, the camera models, CRC-32, writing a database), each usable on
 * its own: the test suites check each against a reference, db_tools
 * renders and evaluates with them, bench/ times them. Same conventions
 * as handpose.h (status codes, ownership, bit-packed images); the
 * library exports these symbols too, and keeps them as stable as the
 * product's within a minor version.
 */
#ifndef HANDPOSE_STAGES_H
#define HANDPOSE_STAGES_H

#include "handpose.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- frames (frame.c) -------------------------------------------------- */

/* Re-check a frame filled by hand (every consumer does so itself). */
HP_API int hp_frame_check(const hp_frame *f);

/* Bytes of one row's pixels (not the stride) for a format, 0 if unknown. */
HP_API int hp_format_bytes_per_pixel(hp_format format);

/* ---- bit-packed masks (mask.c) ----------------------------------------- */

/* Bytes for a width x height mask with rows padded to whole words;
 * 0 if the size is invalid (<= 0 or above the configured maximum). */
HP_API size_t hp_mask_size(int width, int height);

/* Make *m a view on buf (which the caller keeps alive), stride
 * (width + 63) / 64 words. Checks size, alignment and dimensions. The
 * contents are not cleared. */
HP_API int hp_mask_init(hp_mask *m, void *buf, size_t size, int width, int height);

/* Check a mask given by a caller: words aligned, dimensions in range,
 * stride large enough. */
HP_API int hp_mask_check(const hp_mask *m);

/* Value of pixel (x, y) of a valid mask; 0 outside it. */
HP_API int hp_mask_get(const hp_mask *m, int x, int y);

/* The 3 x 3 majority of every pixel (at least 5 of the 9 set; outside the
 * mask counts as clear), in place, 64 pixels per step, no workspace
 * (majority.c): sensor noise's lone pixels and pinholes go. */
HP_API int hp_mask_majority(hp_mask *m);

/* ---- binarization (binarize.c, otsu.c) --------------------------------- */

/* Defaults: AUTO, threshold 128, no inversion, skin Y 40..250,
 * Cb 77..127, Cr 133..173 (Chai & Ngan 1999, with a floor on Y to reject
 * dark noise and a ceiling to reject saturated highlights). */
HP_API void hp_binarize_params_default(hp_binarize_params *p);

/* Binarize frame f into mask m (same width and height, caller-owned).
 * *threshold_out, if not NULL, receives the luma threshold used (OTSU,
 * FIXED) or -1 (SKIN). Padding bits of m are written zero. */
HP_API int hp_binarize(const hp_frame *f, const hp_binarize_params *p, hp_mask *m,
                       int *threshold_out);

/* ---- the learned skin model (skin_model.c, docs/binarize.md) ---------- */

/* Zero the histograms. */
HP_API void hp_skin_counts_clear(hp_skin_counts *c);

/* Count pixel (x, y) of colour frame f as hand (nonzero) or background.
 * HP_ERR_FORMAT for a GREY frame, HP_ERR_PARAM outside the frame. */
HP_API int hp_skin_counts_add(hp_skin_counts *c, const hp_frame *f, int x, int y, int hand);

/* The model from the histograms (*fit, if not NULL: how many samples of
 * each class it classifies right). HP_ERR_PARAM without samples of both
 * classes. Reads c only while it runs. */
HP_API int hp_skin_model_fit(hp_skin_model *m, const hp_skin_counts *c, hp_skin_fit *fit);

/* 1 if the model calls pixel (x, y) of colour frame f hand, 0 if not, or a
 * negative status (as hp_skin_counts_add): the model evaluated directly. */
HP_API int hp_skin_model_classify(const hp_skin_model *m, const hp_frame *f, int x, int y);

/* Luma of the frame as OpenCV's cvtColor(RGB2GRAY) computes it (Q15
 * weights 9798, 19235, 3735, rounded) for RGB24, the Y bytes for YUYV, the bytes for GREY, written to
 * out (width * height bytes, row-major, no padding). For tests and tools. */
HP_API int hp_frame_luma(const hp_frame *f, uint8_t *out, size_t out_size);

/* Histogram of the frame's luma: hist[256] counts. */
HP_API int hp_luma_histogram(const hp_frame *f, uint32_t hist[256]);

/* Otsu's threshold of a 256-bin histogram, exactly: the level t maximising
 * the between-class variance of {<= t} and {> t}, lowest t on ties, 0 when
 * the histogram has a single level. Equals OpenCV's THRESH_OTSU wherever
 * its double arithmetic does not break an exact tie (docs/binarize.md).
 * Total count must be below 2^23. Writes *t. */
HP_API int hp_otsu_threshold(const uint32_t hist[256], int *t);

/* ---- labeling (label.c) ------------------------------------------------ */

/* Workspace bytes for labeling a width x height mask; 0 if invalid. */
HP_API size_t hp_label_workspace_size(int width, int height);

/* Find the 8-connected components of in and keep the largest (ties: the
 * one whose first pixel comes first in raster order). out (same size as
 * in, may be the same mask) receives only that component's pixels; *r its
 * box and area (area 0 and an empty out when in is empty). workspace:
 * caller-owned, 8-byte aligned, hp_label_workspace_size() bytes. Returns
 * the number of components in *count if count is not NULL. */
HP_API int hp_label_largest(const hp_mask *in, hp_mask *out, void *workspace,
                            size_t workspace_size, hp_region *r, int *count);

/* As hp_label_largest, and out also keeps every other component of at
 * least edge_min_area pixels that touches the left, right or bottom edge
 * of the frame: a camera on the back of the hand sees the hand enter from
 * there, and the thumb at rest enters apart from the palm. *r is still the
 * largest component. edge_min_area 0 is hp_label_largest; negative is
 * HP_ERR_PARAM. */
HP_API int hp_label_hand(const hp_mask *in, hp_mask *out, void *workspace, size_t workspace_size,
                         int edge_min_area, hp_region *r, int *count);

/* ---- 64x64 images, downscale (downscale.c) ----------------------------- */

/* Source rectangle for a mode: STRETCH the box itself, SQUARE a square of
 * side max(w, h) centred on it (left/top rounded down), FIXED *fixed, or
 * the whole mask when fixed is NULL or has zero size. */
HP_API int hp_norm_rect(hp_norm_mode mode, const hp_region *r, const hp_rect *fixed,
                        int mask_width, int mask_height, hp_rect *out);

/* Nearest-neighbour downscale of rectangle src of mask m to 64x64, with
 * OpenCV's INTER_NEAREST mapping: sx = src.x + min(floor(x * (1 / (64 /
 * src.width))), src.width - 1), the same in y, evaluated in double as
 * OpenCV does. Pixels of src outside m are background. src may extend past
 * m; its width and height must be in 1..4 * HP_CONFIG_MAX_WIDTH/HEIGHT. */
HP_API int hp_downscale(const hp_mask *m, const hp_rect *src, hp_bitmap64 *out);

/* ---- camera models (camera.c) ----------------------------------------- */

/* Pixel uv[2] of camera-frame point p[3] (p[2] > 0, else HP_ERR_PARAM),
 * exactly as cv2.projectPoints / cv2.fisheye.projectPoints compute it. */
HP_API int hp_camera_project(const hp_camera *c, const double p[3], double uv[2]);

/* The unit ray ray[3] that projects to pixel uv[2] (the inverse of
 * hp_camera_project). HP_ERR_PARAM where the model has no inverse (its
 * distortion folds over there, or the ray would leave the front half). */
HP_API int hp_camera_unproject(const hp_camera *c, const double uv[2], double ray[3]);

/* ---- the sampler (sampler.c) ------------------------------------------- */

/* r[9], row-major: row a is the worn camera's axis a (x right, y down,
 * z optical) in the nominal camera's coordinates, so a ray v of the
 * nominal camera is r v in the worn one's. |yaw|, |pitch| <= 90 and
 * |roll| <= 180, else HP_ERR_PARAM. */
HP_API int hp_mount_rotation(const hp_mount_correction *c, double r[9]);

/* The table of what hp_downscale reads of rectangle src on width x height
 * frames: sampling through it gives hp_downscale's silhouette bit for bit. */
HP_API int hp_sampler_identity(hp_sampler *s, const hp_rect *src, int width, int height);

/* The table for frames of camera cam worn with correction c (NULL: none)
 * to look like the frames of camera db, whose silhouette is rectangle
 * db_rect of its frame (the database's fixed rectangle; the whole frame:
 * 0, 0, width, height). A point whose ray cam sees outside its frame
 * reads the frame's nearest border pixel (a hand reaching the border
 * goes on beyond it, as in the database's view); one cam cannot see at
 * all (behind it, or no ray) reads background. 4,096 model evaluations:
 * make it once per camera and correction, not per frame. */
HP_API int hp_sampler_make(hp_sampler *s, const hp_camera *db, const hp_rect *db_rect, const hp_camera *cam,
                           const hp_mount_correction *c);

/* out = mask m read through s. HP_ERR_SIZE when s was made for another
 * frame size, HP_ERR_PARAM for a table point outside m. */
HP_API int hp_sample(const hp_mask *m, const hp_sampler *s, hp_bitmap64 *out);

/* ---- contour (contour.c) ----------------------------------------------- */

/* Boundary pixels: foreground pixels with a background 4-neighbour (the
 * image is surrounded by background). The result is an 8-connected line. */
HP_API int hp_contour(const hp_bitmap64 *in, hp_bitmap64 *out);

/* ---- HLAC (hlac.c) ----------------------------------------------------- */

/* The 25 masks, row-major 3x3, '1' = pixel must be set; index k of the
 * feature vector. Centre is always set. */
HP_API extern const char *const hp_hlac_masks[HP_HLAC_PATTERNS];

/* Count each pattern on in (zero outside): out[(by * 8 + bx) * 25 + k] is
 * how many pixels of block (bx, by) - columns 8bx..8bx+7, rows 8by..8by+7 -
 * are centres of a match of mask k. Each count <= 64. */
HP_API int hp_hlac(const hp_bitmap64 *in, uint8_t out[HP_HLAC_SIZE]);

/* ---- thinning (thin.c) ------------------------------------------------- */

/* Hilditch thinning of in into out (may be the same), sequential raster
 * passes until one deletes nothing. *area, if not NULL, receives the
 * ridge's pixel count; *passes, if not NULL, the number of passes. */
HP_API int hp_thin(const hp_bitmap64 *in, hp_bitmap64 *out, int *area, int *passes);

/* ---- CRC-32 (crc32.c) --------------------------------------------------- */

/* IEEE CRC-32 as zlib computes it: crc = hp_crc32(0, data, n) for a whole
 * buffer, or chained over pieces. */
HP_API uint32_t hp_crc32(uint32_t crc, const void *data, size_t size);

/* ---- the hand database (db.c, docs/db-format.md) ----------------------- */

/* A header with the paper's constants, the spec's joint names, HP_NORM_FIXED
 * over a 720x480 frame, the spec's camera at the nominal mount and the
 * given entry count. */
HP_API void hp_db_header_default(hp_db_header *h, uint32_t entry_count);

/* The spec's pinhole (90 deg across the width, no distortion, centred)
 * at width x height: what a format-2 database was rendered for. */
HP_API void hp_db_spec_camera(hp_camera *c, uint32_t width, uint32_t height);

/* The rectangle of the database's frame its silhouettes are of: its fixed
 * rectangle, or the whole frame. */
HP_API void hp_sampler_db_view(const hp_db_header *h, hp_rect *rect);

/* Bytes of a database of count entries (0 if count is too large). */
HP_API size_t hp_db_size(uint32_t count);

/* Write a database (header h with its entry_count = src->count, sections
 * derived from src) into out, hp_db_size() bytes, and set its CRCs. The
 * same bytes as db_tools/hpdb.py writes. */
HP_API int hp_db_write(void *out, size_t size, const hp_db_header *h, const hp_db_source *src);

/* ---- search (search.c, docs/search.md) --------------------------------- */

/* Exact search: the entry minimising E among those with P1 <= th1 and
 * P2 <= th2 (ties to the lowest index), and the runner-up the same way.
 * HP_OK, HP_NO_MATCH (all dropped; index -1) or an error. seed (-1 for
 * none) is an entry evaluated first to start the bounds (the previous
 * frame's result); without one, the HP_CONFIG_SEARCH_PROBES entries of
 * most alike coarse silhouette go first. The answer depends on neither.
 * Allocates nothing; uses about 7.5 KiB of stack (24 bytes per
 * HP_CONFIG_SEARCH_MAX_K: docs/search.md). */
HP_API int hp_search(const hp_db *db, const hp_features *q, int32_t seed, hp_match *m);

/* The reference: evaluates the rule on every entry, no bounds. Same answer
 * as hp_search; dropped_p1 + dropped_p2 + evaluated = count. */
HP_API int hp_search_exhaustive(const hp_db *db, const hp_features *q, hp_match *m);

/* The k best (1 <= k <= HP_SEARCH_MAX_K), in (E, index) order: index[j]
 * and, if e_q8 is not NULL, e_q8[j] for j < k (-1 and 0 where fewer than k
 * entries survive the rules); *m as hp_search gives it. Exact: pruning is
 * against the k-th best, so a larger k prunes less. */
HP_API int hp_search_k(const hp_db *db, const hp_features *q, int32_t seed, int k, hp_match *m, int32_t *index,
                       uint64_t *e_q8);

HP_API int hp_search_exhaustive_k(const hp_db *db, const hp_features *q, int k, hp_match *m, int32_t *index,
                                  uint64_t *e_q8);

/* hp_search_k with seeds[0..nseeds) (0 <= nseeds <= HP_SEARCH_MAX_K; -1
 * entries ignored, repeats visited once) evaluated first: the previous
 * frame's k best, so that the k-th best is near its final value from the
 * first entry on and the bounds prune from the start. The answer is the
 * same whatever the seeds; HP_ERR_PARAM for a seed outside the database.
 * budget (0: none) bounds the work: at most that many units (about 200
 * operations each: docs/search.md, "The budget"); a search that needs
 * more stops there and answers from what it has ruled on - exact over the
 * seeds visited and the first m->scanned entries - with m->cut set. Below
 * the budget the answer is the exact one. The caller owns seeds, read
 * only during the call. */
HP_API int hp_search_seeded_k(const hp_db *db, const hp_features *q, const int32_t *seeds, int nseeds, int k,
                              uint32_t budget, hp_match *m, int32_t *index, uint64_t *e_q8);

/* Per-part ranking (parts.c): among candidates cand[0..n) (entries, in
 * the order a search gave them, stopping at the first -1), the k best for
 * each part p, scored by the rule over the part's region of the database's
 * part table mixed with the whole hand's E, others_q8 / 256 of it
 * (0..256): S_p = (256 - others_q8) E_p + others_q8 E, E in Q8; ties to
 * the earlier candidate. best[p * k + j] and score[p * k + j] in ascending
 * score order, -1 and 0 where fewer than k. The caller owns cand, best and
 * score (HP_PARTS * k entries each); HP_ERR_NULL for a NULL pointer,
 * HP_ERR_PARAM for a database without a part table (HP_DB_FLAG_PARTS),
 * k outside 1..HP_SEARCH_MAX_K or a candidate outside the database.
 * Allocates nothing. */
HP_API int hp_parts_rank(const hp_db *db, const hp_features *q, const int32_t *cand, int n, int k, uint32_t others_q8,
                         int32_t *best, uint64_t *score);

/* The instruction set hp_search uses on this CPU: "avx512", "avx2", "neon" or
 * "scalar" (every one gives the same answers). A static string. */
HP_API const char *hp_search_simd(void);

#ifdef __cplusplus
}
#endif

#endif /* HANDPOSE_STAGES_H */

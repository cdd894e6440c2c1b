/* hp_config.h - compile-time configuration of libhandpose.
 *
 * Every value has a default; override it with -D on the compiler command
 * line (or a header included before this one) when building the library.
 * The library and every program using it must be built with the same
 * values, since buffer sizes depend on them.
 */
#ifndef HP_CONFIG_H
#define HP_CONFIG_H

/* Largest frame accepted, in pixels. Frames above either limit are refused
 * with HP_ERR_TOO_LARGE. Workspaces scale with the frame actually given, not
 * with these limits. Their product must stay below 2^23 so that Otsu's
 * threshold matches OpenCV's (which skips classes below FLT_EPSILON). */
#ifndef HP_CONFIG_MAX_WIDTH
#define HP_CONFIG_MAX_WIDTH 2048
#endif
#ifndef HP_CONFIG_MAX_HEIGHT
#define HP_CONFIG_MAX_HEIGHT 2048
#endif

/* Default smallest hand region (pixels of the largest component in the
 * frame) below which hp_features_extract() reports HP_NO_HAND. A run-time
 * parameter (hp_params.min_area); this is only its default. */
#ifndef HP_CONFIG_MIN_HAND_AREA
#define HP_CONFIG_MIN_HAND_AREA 400
#endif

/* The hand is the largest region plus every region of at least this many
 * pixels entering the frame from its left, right or bottom edge (the thumb
 * at rest, apart from the palm; hp_label_hand). 0: the largest only, as
 * the paper. A database is built with the default: change both together. */
#ifndef HP_CONFIG_EDGE_REGION_AREA
#define HP_CONFIG_EDGE_REGION_AREA 1000
#endif

/* Entries the search visits first when it has no seed (independent
 * queries): those whose 8x8-block silhouette occupancy differs least from
 * the input's. They only order the scan, so any value gives the same
 * answer; 0 turns the probe pass off. */
#ifndef HP_CONFIG_SEARCH_PROBES
#define HP_CONFIG_SEARCH_PROBES 8
#endif

/* 1: on x86-64 the search uses AVX-512 (F and VPOPCNTDQ) where the CPU
 * has it, else AVX2, else scalar code; all give the same answer. 0 leaves
 * AVX-512 out (AVX2 at most). */
#ifndef HP_CONFIG_SEARCH_AVX512
#define HP_CONFIG_SEARCH_AVX512 1
#endif

/* The most entries hp_search_k returns (HP_SEARCH_MAX_K). The search keeps
 * them on the stack, 24 bytes each (6 KiB at 256); the programs keep 12
 * bytes per part and entry for hp_parts_rank's lists (15 KiB at 256). */
#ifndef HP_CONFIG_SEARCH_MAX_K
#define HP_CONFIG_SEARCH_MAX_K 256
#endif

/* Per-part answers (hp_parts_rank): how many of the whole hand's best
 * entries each part is chosen from (by default all HP_CONFIG_SEARCH_MAX_K),
 * and the weight of the whole hand's E in a part's score, Q8 (20 = 0.08).
 * Both measured on the validation suites (docs/accuracy.md). Defaults for
 * the programs; the library takes both as arguments. */
#ifndef HP_CONFIG_PARTS_CANDIDATES
#define HP_CONFIG_PARTS_CANDIDATES HP_CONFIG_SEARCH_MAX_K
#endif
#ifndef HP_CONFIG_PARTS_OTHERS_Q8
#define HP_CONFIG_PARTS_OTHERS_Q8 20
#endif

#endif /* HP_CONFIG_H */

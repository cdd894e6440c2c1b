/* hp_config.h - every compile-time knob of libhandpose, in one place.
 *
 * Each value has a default; override it with -D on the compiler command
 * line (or a header included before this one) when building the library.
 * The library and every program using it must be built with the same
 * values, since buffer sizes depend on them. Values out of range do not
 * compile: the checks are the block at the end of this file.
 */
#ifndef HP_CONFIG_H
#define HP_CONFIG_H

/* Largest frame accepted, in pixels (16..8192 each). Frames above either
 * limit are refused with HP_ERR_TOO_LARGE. Workspaces scale with the frame
 * actually given, not with these limits. Their product must stay below
 * 2^23 so that Otsu's threshold matches OpenCV's (which skips classes
 * below FLT_EPSILON). */
#ifndef HP_CONFIG_MAX_WIDTH
#define HP_CONFIG_MAX_WIDTH 2048
#endif
#ifndef HP_CONFIG_MAX_HEIGHT
#define HP_CONFIG_MAX_HEIGHT 2048
#endif

/* Default smallest hand region (pixels of the largest component in the
 * frame, >= 1) below which hp_features_extract() reports HP_NO_HAND. A
 * run-time parameter (hp_params.min_area); this is only its default. */
#ifndef HP_CONFIG_MIN_HAND_AREA
#define HP_CONFIG_MIN_HAND_AREA 400
#endif

/* The hand is the largest region plus every region of at least this many
 * pixels (>= 0) entering the frame from its left, right or bottom edge
 * (the thumb at rest, apart from the palm; hp_label_hand). 0: the largest
 * only, as the paper. A database is built with the default: change both
 * together. The default of the run-time hp_params.edge_min_area. */
#ifndef HP_CONFIG_EDGE_REGION_AREA
#define HP_CONFIG_EDGE_REGION_AREA 1000
#endif

/* Entries the search visits first when it has no seed (independent
 * queries, 0..64): those whose 8x8-block silhouette occupancy differs
 * least from the input's. They only order the scan, so any value gives the
 * same answer; 0 turns the probe pass off. */
#ifndef HP_CONFIG_SEARCH_PROBES
#define HP_CONFIG_SEARCH_PROBES 8
#endif

/* 1: on x86-64 the search uses AVX-512 (F and VPOPCNTDQ) where the CPU
 * has it, else AVX2, else scalar code; all give the same answer. 0 leaves
 * AVX-512 out (AVX2 at most). */
#ifndef HP_CONFIG_SEARCH_AVX512
#define HP_CONFIG_SEARCH_AVX512 1
#endif

/* Defined (to anything): no per-instruction-set copies and no intrinsics,
 * one portable build everywhere (the reference the SIMD kernels are tested
 * against). Undefined by default: x86-64 Linux with GCC gets per-ISA
 * copies of the hot loops and the AVX2/AVX-512 kernels (lib/search_x86.c);
 * other platforms are portable anyway. */
/* #define HP_CONFIG_NO_TARGET_CLONES */

/* The most entries hp_search_k returns (HP_SEARCH_MAX_K), 2..1024: the
 * search always keeps the runner-up, so 1 is no smaller. The search keeps
 * them on the stack, 24 bytes each (6 KiB at 256); hp_pose_estimate's
 * workspace holds 116 bytes per entry, its lists for the whole hand and the
 * five parts (hp_pose_workspace_size(): 29,704 bytes at 256). */
#ifndef HP_CONFIG_SEARCH_MAX_K
#define HP_CONFIG_SEARCH_MAX_K 256
#endif

/* hp_pose_estimate's defaults (hp_pose_params_default), measured on the
 * validation suites (docs/accuracy.md): the pose of a frame from its
 * HP_CONFIG_POSE_K best entries (1..HP_CONFIG_SEARCH_MAX_K); per part, the
 * search's HP_CONFIG_PARTS_CANDIDATES best are ranked again
 * (1..HP_CONFIG_SEARCH_MAX_K), with the whole hand's E weighing
 * HP_CONFIG_PARTS_OTHERS_Q8 / 256 in a part's score (0..256; 20 = 0.08). */
#ifndef HP_CONFIG_POSE_K
#define HP_CONFIG_POSE_K HP_CONFIG_SEARCH_MAX_K
#endif
#ifndef HP_CONFIG_PARTS_CANDIDATES
#define HP_CONFIG_PARTS_CANDIDATES HP_CONFIG_SEARCH_MAX_K
#endif
#ifndef HP_CONFIG_PARTS_OTHERS_Q8
#define HP_CONFIG_PARTS_OTHERS_Q8 20
#endif

/* The search's work a frame at most (hp_pose_params.budget), in its units
 * of about 200 operations (docs/search.md, "The budget"), 0 (no bound) or
 * 1000..10000000: chosen so that the board's worst frame fits 30 fps with
 * margin (docs/benchmarks.md) at a measured accuracy cost (docs/accuracy.md). */
#ifndef HP_CONFIG_POSE_BUDGET
#define HP_CONFIG_POSE_BUDGET 8000
#endif

/* ---- range checks ------------------------------------------------------- */

#if HP_CONFIG_MAX_WIDTH < 16 || HP_CONFIG_MAX_WIDTH > 8192
#error "HP_CONFIG_MAX_WIDTH must be 16..8192"
#endif
#if HP_CONFIG_MAX_HEIGHT < 16 || HP_CONFIG_MAX_HEIGHT > 8192
#error "HP_CONFIG_MAX_HEIGHT must be 16..8192"
#endif
#if (HP_CONFIG_MAX_WIDTH) * (HP_CONFIG_MAX_HEIGHT) >= 8388608
#error "HP_CONFIG_MAX_WIDTH * HP_CONFIG_MAX_HEIGHT must be below 2^23 (Otsu's threshold as OpenCV computes it)"
#endif
#if HP_CONFIG_MIN_HAND_AREA < 1
#error "HP_CONFIG_MIN_HAND_AREA must be at least 1"
#endif
#if HP_CONFIG_EDGE_REGION_AREA < 0
#error "HP_CONFIG_EDGE_REGION_AREA must be at least 0"
#endif
#if HP_CONFIG_SEARCH_PROBES < 0 || HP_CONFIG_SEARCH_PROBES > 64
#error "HP_CONFIG_SEARCH_PROBES must be 0..64"
#endif
#if HP_CONFIG_SEARCH_AVX512 != 0 && HP_CONFIG_SEARCH_AVX512 != 1
#error "HP_CONFIG_SEARCH_AVX512 must be 0 or 1"
#endif
#if HP_CONFIG_SEARCH_MAX_K < 2 || HP_CONFIG_SEARCH_MAX_K > 1024
#error "HP_CONFIG_SEARCH_MAX_K must be 2..1024"
#endif
#if HP_CONFIG_POSE_K < 1 || HP_CONFIG_POSE_K > HP_CONFIG_SEARCH_MAX_K
#error "HP_CONFIG_POSE_K must be 1..HP_CONFIG_SEARCH_MAX_K"
#endif
#if HP_CONFIG_PARTS_CANDIDATES < 1 || HP_CONFIG_PARTS_CANDIDATES > HP_CONFIG_SEARCH_MAX_K
#error "HP_CONFIG_PARTS_CANDIDATES must be 1..HP_CONFIG_SEARCH_MAX_K"
#endif
#if HP_CONFIG_POSE_BUDGET != 0 && (HP_CONFIG_POSE_BUDGET < 1000 || HP_CONFIG_POSE_BUDGET > 10000000)
#error "HP_CONFIG_POSE_BUDGET must be 0 or 1000..10000000"
#endif
#if HP_CONFIG_PARTS_OTHERS_Q8 < 0 || HP_CONFIG_PARTS_OTHERS_Q8 > 256
#error "HP_CONFIG_PARTS_OTHERS_Q8 must be 0..256"
#endif

/* ---- the values as one number ------------------------------------------
 *
 * hp_config_check(HP_CONFIG_SIGNATURE) compares a program's values with
 * its library's: buffer sizes and defaults depend on them, so a program
 * compiled against other values than the library was built with is
 * refused (HP_ERR_CONFIG) instead of overrunning a buffer. FNV-1a over
 * the values, 32 bits. */
#define HP_CONFIG_MIX(h, v) (((((unsigned long)(h)) ^ ((unsigned long)(v) & 0xfffffffful)) * 16777619ul) & 0xfffffffful)
#define HP_CONFIG_SIGNATURE \
    HP_CONFIG_MIX(HP_CONFIG_MIX(HP_CONFIG_MIX(HP_CONFIG_MIX(HP_CONFIG_MIX(HP_CONFIG_MIX(HP_CONFIG_MIX(             \
    HP_CONFIG_MIX(HP_CONFIG_MIX(HP_CONFIG_MIX(HP_CONFIG_MIX(2166136261ul, HP_CONFIG_MAX_WIDTH),                  \
    HP_CONFIG_MAX_HEIGHT), HP_CONFIG_MIN_HAND_AREA), HP_CONFIG_EDGE_REGION_AREA), HP_CONFIG_SEARCH_PROBES),         \
    HP_CONFIG_SEARCH_AVX512), HP_CONFIG_SEARCH_MAX_K), HP_CONFIG_POSE_K), HP_CONFIG_PARTS_CANDIDATES),             \
    HP_CONFIG_PARTS_OTHERS_Q8), HP_CONFIG_POSE_BUDGET)

#endif /* HP_CONFIG_H */

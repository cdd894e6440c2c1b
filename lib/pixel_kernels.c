/* pixel_kernels.c - the scalar table of pixel_kernels.h and the choice of
 * a table. */
#include "pixel_kernels.h"

static void learned_rgb_scalar(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    hp_learned_rgb_body(p, n, lut, flags);
}

static void learned_yuyv_scalar(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    hp_learned_yuyv_body(p, n, lut, flags);
}

static void majority_row_scalar(const uint64_t *up, const uint64_t *cur, const uint64_t *down, uint64_t *out, int n)
{
    hp_majority_row_body(up, cur, down, out, 0, n);
}

const hp_pixel_kernels hp_pixel_kernels_scalar = {"scalar", learned_rgb_scalar, learned_yuyv_scalar,
                                                  majority_row_scalar};

const hp_pixel_kernels *const *hp_pixel_kernels_all(int *n)
{
    static const hp_pixel_kernels *all[4];
    int k = 0;
    all[k++] = &hp_pixel_kernels_scalar;
#if HP_X86_DISPATCH
    if (__builtin_cpu_supports("ssse3"))
        all[k++] = &hp_pixel_kernels_ssse3;
    if (__builtin_cpu_supports("avx2"))
        all[k++] = &hp_pixel_kernels_avx2;
#elif HP_NEON_KERNELS
    all[k++] = &hp_pixel_kernels_neon;
#endif
    *n = k;
    return all;
}

const hp_pixel_kernels *hp_pixel_kernels_select(void)
{
#if HP_X86_DISPATCH
    if (__builtin_cpu_supports("avx2"))
        return &hp_pixel_kernels_avx2;
    if (__builtin_cpu_supports("ssse3"))
        return &hp_pixel_kernels_ssse3;
    return &hp_pixel_kernels_scalar;
#elif HP_NEON_KERNELS
    return &hp_pixel_kernels_neon;
#else
    return &hp_pixel_kernels_scalar;
#endif
}

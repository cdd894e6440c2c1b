/* fuzz_profile.c - bytes as an operator profile (profile_load: camera,
 * mount, learned skin), and what the programs do with one that loads: the
 * sampler against the small database and the skin's binarization table. */
#include "fuzz_util.h"
#include "profile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static profile p;
    static hp_sampler s;
    static hp_skin_lut lut;
    hp_params params;
    char err[256];
    if (profile_load(&p, fuzz_file(data, size, ".ini")) != 0)
        return 0;
    hp_params_default(&params);
    profile_binarize(&p, &lut, &params);
    profile_sampler(&p, 0, fuzz_small_db(), &s, err, sizeof err);
    return 0;
}

/* features.c - the whole chain: frame -> mask -> hand regions ->
 * 64x64 silhouette (downscaled, or read through a sampler) -> contour +
 * HLAC, ridge line. */
#include <string.h>

#include "hp_internal.h"

/* Workspace: the frame's mask, then the labeling workspace. */
size_t hp_features_workspace_size(int width, int height)
{
    size_t mask = hp_mask_size(width, height), label = hp_label_workspace_size(width, height);
    if (!mask || !label)
        return 0;
    return mask + label;
}

int hp_features_extract(const hp_frame *f, const hp_params *p, void *workspace,
                        size_t workspace_size, hp_features *out)
{
    hp_params def;
    hp_mask mask;
    size_t mask_bytes;
    int st;

    if (!f || !workspace || !out)
        return HP_ERR_NULL;
    if ((st = hp_frame_check(f)) != HP_OK)
        return st;
    if (!p) {
        hp_params_default(&def);
        p = &def;
    }
    if (p->min_area < 1 || p->edge_min_area < 0)
        return HP_ERR_PARAM;
    if (!HP_ALIGNED8(workspace))
        return HP_ERR_ALIGN;
    if (workspace_size < hp_features_workspace_size(f->width, f->height))
        return HP_ERR_BUFFER;
    mask_bytes = hp_mask_size(f->width, f->height);
    if ((st = hp_mask_init(&mask, workspace, mask_bytes, f->width, f->height)) != HP_OK)
        return st;

    memset(out, 0, sizeof *out);
    if ((st = hp_binarize(f, &p->binarize, &mask, &out->threshold)) != HP_OK ||
        (p->majority && (st = hp_mask_majority(&mask)) != HP_OK))
        return st;
    if ((st = hp_label_hand(&mask, &mask, (uint8_t *)workspace + mask_bytes, workspace_size - mask_bytes,
                            p->edge_min_area, &out->hand, NULL)) != HP_OK)
        return st;
    if (out->hand.area < p->min_area)
        return HP_NO_HAND;
    if (p->sampler) { /* another camera, or this one worn turned: the table's points */
        out->source.x = out->source.y = 0;
        out->source.width = f->width;
        out->source.height = f->height;
        if ((st = hp_sample(&mask, p->sampler, &out->silhouette)) != HP_OK)
            return st;
    } else {
        if ((st = hp_norm_rect(p->norm, &out->hand, &p->fixed_rect, f->width, f->height, &out->source)) != HP_OK)
            return st;
        if ((st = hp_downscale(&mask, &out->source, &out->silhouette)) != HP_OK)
            return st;
    }
    if ((st = hp_contour(&out->silhouette, &out->contour)) != HP_OK)
        return st;
    if ((st = hp_hlac(&out->contour, out->hlac)) != HP_OK)
        return st;
    return hp_thin(&out->silhouette, &out->ridge, &out->ridge_area, NULL);
}

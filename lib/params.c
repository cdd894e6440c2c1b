/* params.c - the feature settings: the defaults, and those a database
 * fixes (its normalization, fixed rectangle and edge-region area, which its
 * entries were made with: a query made otherwise matches nothing alike). */
#include <stdio.h>

#include "hp_internal.h"

void hp_params_default(hp_params *p)
{
    if (!p)
        return;
    hp_binarize_params_default(&p->binarize);
    p->norm = HP_NORM_FIXED;
    p->fixed_rect.x = p->fixed_rect.y = 0;
    p->fixed_rect.width = p->fixed_rect.height = 0;
    p->min_area = HP_CONFIG_MIN_HAND_AREA;
    p->edge_min_area = HP_CONFIG_EDGE_REGION_AREA;
    p->sampler = NULL;
    p->majority = 0;
}

int hp_params_for_db(hp_params *p, const hp_db_header *h)
{
    if (!p || !h)
        return HP_ERR_NULL;
    if (h->norm_mode > HP_NORM_FIXED || h->edge_min_area > INT32_MAX)
        return HP_ERR_PARAM;
    p->norm = (hp_norm_mode)h->norm_mode;
    p->fixed_rect = h->fixed_rect;
    p->edge_min_area = (int)h->edge_min_area;
    return HP_OK;
}

static const char *norm_name(unsigned mode)
{
    return mode == HP_NORM_STRETCH ? "stretch" : mode == HP_NORM_SQUARE ? "square"
           : mode == HP_NORM_FIXED ? "fixed" : "unknown";
}

static int same_rect(const hp_rect *a, const hp_rect *b)
{
    int a_whole = a->width == 0 || a->height == 0, b_whole = b->width == 0 || b->height == 0;
    if (a_whole || b_whole)
        return a_whole == b_whole;
    return a->x == b->x && a->y == b->y && a->width == b->width && a->height == b->height;
}

int hp_params_check_db(const hp_params *p, const hp_db_header *h, char *why, size_t why_size)
{
    if (!p || !h || (!why && why_size))
        return HP_ERR_NULL;
    if (why && why_size)
        why[0] = '\0';
    if (p->edge_min_area < 0 || (uint32_t)p->edge_min_area != h->edge_min_area) {
        if (why && why_size)
            snprintf(why, why_size, "edge_min_area: the settings' %d pixels, the database's %lu", p->edge_min_area,
                     (unsigned long)h->edge_min_area);
        return HP_ERR_DB_SETTINGS;
    }
    if (p->sampler) /* the silhouette is read through the table: norm and fixed_rect are not used */
        return HP_OK;
    if ((unsigned)p->norm != h->norm_mode) {
        if (why && why_size)
            snprintf(why, why_size, "normalization: the settings' %s, the database's %s", norm_name(p->norm),
                     norm_name(h->norm_mode));
        return HP_ERR_DB_SETTINGS;
    }
    if (p->norm == HP_NORM_FIXED && !same_rect(&p->fixed_rect, &h->fixed_rect)) {
        if (why && why_size)
            snprintf(why, why_size, "fixed rectangle: the settings' %d,%d %dx%d, the database's %d,%d %dx%d",
                     p->fixed_rect.x, p->fixed_rect.y, p->fixed_rect.width, p->fixed_rect.height,
                     h->fixed_rect.x, h->fixed_rect.y, h->fixed_rect.width, h->fixed_rect.height);
        return HP_ERR_DB_SETTINGS;
    }
    return HP_OK;
}

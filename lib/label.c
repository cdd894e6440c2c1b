/* label.c - largest 8-connected component, by run-based union-find;
 * optionally with the regions entering the frame from its sides or bottom.
 *
 * Runs (maximal horizontal stretches of set bits) are read off the packed
 * rows with count-trailing-zeros, in raster order. A run is joined with
 * every run of the row above that overlaps it or touches it diagonally.
 * Union by lower index keeps each set's root at its first run in raster
 * order, which is exactly the tie-break we need; path halving keeps finds
 * short. Memory: at most ceil(width / 2) runs per row.
 */
#include <string.h>

#include "hp_internal.h"

typedef struct {
    uint16_t x0, x1;   /* inclusive */
    int32_t parent;
} run_t;

typedef struct {
    int32_t area;
    uint16_t xmin, xmax, ymin, ymax;
} stats_t;

static size_t max_runs(int width, int height)
{
    return (size_t)((width + 1) / 2) * (size_t)height;
}

size_t hp_label_workspace_size(int width, int height)
{
    if (!hp_dims_ok(width, height) || !hp_dims_in_range(width, height))
        return 0;
    /* run array, per-row start index (+1), per-root statistics */
    return max_runs(width, height) * (sizeof(run_t) + sizeof(stats_t)) +
           ((size_t)height + 1) * sizeof(int32_t) + 8;
}

static int32_t find_root(run_t *runs, int32_t i)
{
    while (runs[i].parent != i) {
        runs[i].parent = runs[runs[i].parent].parent;
        i = runs[i].parent;
    }
    return i;
}

static void unite(run_t *runs, int32_t a, int32_t b)
{
    a = find_root(runs, a);
    b = find_root(runs, b);
    if (a < b)
        runs[b].parent = a;
    else if (b < a)
        runs[a].parent = b;
}

/* First position >= x in [x, width) whose bit equals want, or width. */
static int next_bit(const uint64_t *row, int x, int width, int want)
{
    int wi = x >> 6, nw = (width + 63) >> 6;
    uint64_t v;
    if (x >= width)
        return width;
    v = (want ? row[wi] : ~row[wi]) & (~0ull << (x & 63));
    while (v == 0) {
        if (++wi >= nw)
            return width;
        v = want ? row[wi] : ~row[wi];
    }
    x = (wi << 6) + hp_ctz64(v);
    return x < width ? x : width;
}

/* Whether the component with stats s is kept beside the largest: at least
 * edge_min_area pixels and touching the left, right or bottom edge. */
static int edge_kept(const stats_t *s, int width, int height, int edge_min_area)
{
    return edge_min_area > 0 && s->area >= edge_min_area &&
           (s->xmin == 0 || s->xmax == width - 1 || s->ymax == height - 1);
}

static int label_keep(const hp_mask *in, hp_mask *out, void *workspace, size_t workspace_size,
                      int edge_min_area, hp_region *r, int *count)
{
    run_t *runs;
    stats_t *st;
    int32_t *row_start;
    int32_t n = 0, best = -1, i;
    int y, y0, y1, status, components = 0;

    if (!in || !out || !workspace || !r)
        return HP_ERR_NULL;
    if ((status = hp_mask_check(in)) != HP_OK || (status = hp_mask_check(out)) != HP_OK)
        return status;
    if (out->width != in->width || out->height != in->height)
        return HP_ERR_SIZE;
    if (!HP_ALIGNED8(workspace))
        return HP_ERR_ALIGN;
    if (workspace_size < hp_label_workspace_size(in->width, in->height))
        return HP_ERR_BUFFER;

    runs = (run_t *)workspace;
    st = (stats_t *)(runs + max_runs(in->width, in->height));
    row_start = (int32_t *)(st + max_runs(in->width, in->height));

    for (y = 0; y < in->height; y++) {
        const uint64_t *row = in->words + (size_t)y * (size_t)in->stride_words;
        int x = 0;
        int32_t p, pend, c;
        row_start[y] = n;
        for (;;) {
            int e;
            x = next_bit(row, x, in->width, 1);
            if (x >= in->width)
                break;
            e = next_bit(row, x, in->width, 0);
            runs[n].x0 = (uint16_t)x;
            runs[n].x1 = (uint16_t)(e - 1);
            runs[n].parent = n;
            n++;
            x = e;
        }
        if (y == 0)
            continue;
        /* merge with the row above: runs touch when [x0-1, x1+1] overlaps */
        p = row_start[y - 1];
        pend = row_start[y];
        c = row_start[y];
        while (p < pend && c < n) {
            if ((int)runs[p].x1 + 1 < (int)runs[c].x0) {
                p++;
            } else if ((int)runs[c].x1 + 1 < (int)runs[p].x0) {
                c++;
            } else {
                unite(runs, p, c);
                if (runs[p].x1 < runs[c].x1)
                    p++;
                else
                    c++;
            }
        }
    }
    row_start[in->height] = n;

    /* statistics per root; roots are their set's first run in raster order */
    for (y = 0; y < in->height; y++) {
        for (i = row_start[y]; i < row_start[y + 1]; i++) {
            int32_t root = find_root(runs, i);
            stats_t *s = &st[root];
            if (root == i) {
                s->area = 0;
                s->xmin = runs[i].x0;
                s->xmax = runs[i].x1;
                s->ymin = s->ymax = (uint16_t)y;
                components++;
            }
            s->area += runs[i].x1 - runs[i].x0 + 1;
            if (runs[i].x0 < s->xmin) s->xmin = runs[i].x0;
            if (runs[i].x1 > s->xmax) s->xmax = runs[i].x1;
            s->ymax = (uint16_t)y;
        }
    }
    for (i = 0; i < n; i++)
        if (runs[i].parent == i && (best < 0 || st[i].area > st[best].area))
            best = i;

    /* out may alias in: the runs already hold everything needed */
    for (y = 0; y < out->height; y++)
        memset(out->words + (size_t)y * (size_t)out->stride_words, 0,
               (size_t)out->stride_words * sizeof(uint64_t));
    memset(r, 0, sizeof *r);
    if (count)
        *count = components;
    if (best < 0)
        return HP_OK;

    /* the largest alone lies in its own rows; edge regions may be anywhere */
    y0 = edge_min_area > 0 ? 0 : st[best].ymin;
    y1 = edge_min_area > 0 ? in->height - 1 : st[best].ymax;
    for (y = y0; y <= y1; y++) {
        uint64_t *row = out->words + (size_t)y * (size_t)out->stride_words;
        for (i = row_start[y]; i < row_start[y + 1]; i++) {
            int x0, x1;
            int32_t root = runs[i].parent == best ? best : find_root(runs, i);
            if (root != best && !edge_kept(&st[root], in->width, in->height, edge_min_area))
                continue;
            x0 = runs[i].x0;
            x1 = runs[i].x1;
            while (x0 <= x1) {
                int wi = x0 >> 6, b0 = x0 & 63;
                int b1 = (x1 >> 6) == wi ? (x1 & 63) : 63;
                uint64_t bits = (b1 - b0 == 63) ? ~0ull : (((1ull << (b1 - b0 + 1)) - 1u) << b0);
                row[wi] |= bits;
                x0 = (wi << 6) + b1 + 1;
            }
        }
    }
    r->x = st[best].xmin;
    r->y = st[best].ymin;
    r->width = st[best].xmax - st[best].xmin + 1;
    r->height = st[best].ymax - st[best].ymin + 1;
    r->area = st[best].area;
    r->first_x = runs[best].x0;
    r->first_y = st[best].ymin; /* the root is the first run */
    return HP_OK;
}

int hp_label_largest(const hp_mask *in, hp_mask *out, void *workspace,
                     size_t workspace_size, hp_region *r, int *count)
{
    return label_keep(in, out, workspace, workspace_size, 0, r, count);
}

int hp_label_hand(const hp_mask *in, hp_mask *out, void *workspace, size_t workspace_size,
                  int edge_min_area, hp_region *r, int *count)
{
    if (edge_min_area < 0)
        return HP_ERR_PARAM;
    return label_keep(in, out, workspace, workspace_size, edge_min_area, r, count);
}

/* dem_grid.c - the cell grid (see dem_grid.h). */
#include "dem_grid.h"
#include <math.h>   /* ceil */
#include <stdlib.h> /* realloc, free */

static int grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return 0;
    void *q = realloc(*p, need * elem);
    if (q == NULL)
        return -1;
    *p = q;
    *cap = need;
    return 0;
}

int dem_grid_build(dem_grid_t *g, size_t n, const double *x, const double *y, const double *z,
                   const double lo[3], const double hi[3], double cell_m)
{
    size_t ncell = 1;
    for (int k = 0; k < 3; k++) {
        double span = hi[k] - lo[k];
        int d = span > 0.0 ? (int)ceil(span / cell_m) : 1;
        g->dims[k] = d < 1 ? 1 : d;
        g->lo[k] = lo[k];
        ncell *= (size_t)g->dims[k];
    }
    g->inv_cell = 1.0 / cell_m;
    g->ncell = ncell;
    if (grow((void **)&g->start, &g->cap_cell, ncell + 1, sizeof *g->start) != 0)
        return -1;
    if (n > g->cap_item) {
        /* items and cell_of share one capacity. */
        size_t cap = g->cap_item;
        if (grow((void **)&g->items, &cap, n, sizeof *g->items) != 0)
            return -1;
        cap = g->cap_item;
        if (grow((void **)&g->cell_of, &cap, n, sizeof *g->cell_of) != 0)
            return -1;
        g->cap_item = n;
    }
    for (size_t c = 0; c <= ncell; c++)
        g->start[c] = 0;
    for (size_t i = 0; i < n; i++) {
        int c[3];
        dem_grid_coords(g, x[i], y[i], z[i], c);
        uint32_t ci = (uint32_t)dem_grid_index(g, c[0], c[1], c[2]);
        g->cell_of[i] = ci;
        g->start[ci + 1]++;
    }
    for (size_t c = 0; c < ncell; c++)
        g->start[c + 1] += g->start[c];
    /* Now start[c + 1] is the end of cell c. Filling each cell from its end
     * backwards leaves start[c + 1] at the cell's first item, in ascending i. */
    for (size_t i = n; i-- > 0;)
        g->items[--g->start[g->cell_of[i] + 1]] = (uint32_t)i;
    for (size_t c = 0; c < ncell; c++)
        g->start[c] = g->start[c + 1];
    g->start[ncell] = (uint32_t)n;
    return 0;
}

void dem_grid_bounds(size_t n, const double *x, const double *y, const double *z, double lo[3],
                     double hi[3])
{
    lo[0] = hi[0] = x[0];
    lo[1] = hi[1] = y[0];
    lo[2] = hi[2] = z[0];
    for (size_t i = 1; i < n; i++) {
        const double p[3] = { x[i], y[i], z[i] };
        for (int k = 0; k < 3; k++) {
            lo[k] = p[k] < lo[k] ? p[k] : lo[k];
            hi[k] = p[k] > hi[k] ? p[k] : hi[k];
        }
    }
}

void dem_grid_free(dem_grid_t *g)
{
    free(g->start);
    free(g->items);
    free(g->cell_of);
    *g = (dem_grid_t){ 0 };
}

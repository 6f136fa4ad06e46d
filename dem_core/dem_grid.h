/* dem_grid.h - a uniform cell grid over particle centres, for finding pairs in O(N).
 *
 * Cells are at least as large as the longest pair distance searched, so every pair
 * within that distance lies in the same or an adjacent cell (27 in 3D). Binning is
 * a counting sort: no per-cell lists, two passes over the particles. One walk
 * (dem_grid_walk_t) visits the candidates; the bond search, the neighbour list
 * and the packing all use it, so they see the pairs in one order. */
#ifndef DEM_GRID_H
#define DEM_GRID_H

#include <stdbool.h> /* bool */
#include <stddef.h> /* size_t */
#include <stdint.h> /* uint32_t */

typedef struct {
    double lo[3];      /* corner of cell (0,0,0) */
    double inv_cell;   /* 1 / cell size */
    int dims[3];       /* cells along x, y, z */
    size_t ncell;
    uint32_t *start;   /* ncell + 1: items of cell c are items[start[c] .. start[c+1]) */
    uint32_t *items;   /* particle indices, sorted by cell */
    uint32_t *cell_of; /* cell of each particle */
    size_t cap_cell, cap_item;
} dem_grid_t;

/* Bins particles 0..n-1 (SoA coordinates) into cells of at least cell_m over the
 * box lo..hi (points outside are clamped into the border cells, which keeps them
 * findable). 0, or -1 when out of memory. Reuses the grid's buffers. */
int dem_grid_build(dem_grid_t *g, size_t n, const double *x, const double *y, const double *z,
                   const double lo[3], const double hi[3], double cell_m);

void dem_grid_free(dem_grid_t *g);

/* The box lo..hi around particles 0..n-1 (n >= 1). */
void dem_grid_bounds(size_t n, const double *x, const double *y, const double *z, double lo[3],
                     double hi[3]);

/* The cell coordinates of a point, clamped into the grid. */
static inline void dem_grid_coords(const dem_grid_t *g, double x, double y, double z, int c[3])
{
    const double p[3] = { x, y, z };
    for (int k = 0; k < 3; k++) {
        double f = (p[k] - g->lo[k]) * g->inv_cell;
        int i = f > 0.0 ? (int)f : 0;
        c[k] = i < g->dims[k] ? i : g->dims[k] - 1;
    }
}

static inline size_t dem_grid_index(const dem_grid_t *g, int cx, int cy, int cz)
{
    return ((size_t)cz * (size_t)g->dims[1] + (size_t)cy) * (size_t)g->dims[0] + (size_t)cx;
}

/* The walk over particle i's candidates: every j > i in its cell and the 26
 * around it, the cells in z, then y, then x order (ascending), each cell's
 * particles in ascending index. The callers make their pairs in this order,
 * and the packing sums its forces in it: the order is part of the bits.
 *
 *     dem_grid_walk_t w;
 *     dem_grid_walk_start(&w, g, i, x[i], y[i], z[i]);
 *     for (uint32_t j; dem_grid_walk_next(&w, &j);)
 *         ...
 */
typedef struct {
    const dem_grid_t *g;
    uint32_t i;
    int lo[3], hi[3];  /* the cells walked, clamped into the grid */
    int at[3];         /* the cell being walked */
    uint32_t q, end;   /* its items not yet visited */
} dem_grid_walk_t;

static inline void dem_grid_walk_start(dem_grid_walk_t *w, const dem_grid_t *g, size_t i, double x,
                                       double y, double z)
{
    int c[3];
    dem_grid_coords(g, x, y, z, c);
    w->g = g;
    w->i = (uint32_t)i;
    for (int k = 0; k < 3; k++) {
        w->lo[k] = c[k] > 0 ? c[k] - 1 : 0;
        w->hi[k] = c[k] + 1 < g->dims[k] ? c[k] + 1 : g->dims[k] - 1;
        w->at[k] = w->lo[k];
    }
    w->at[0]--; /* the first dem_grid_walk_next steps into the first cell */
    w->q = w->end = 0;
}

/* The next candidate into *j; false when there is none left. */
static inline bool dem_grid_walk_next(dem_grid_walk_t *w, uint32_t *j)
{
    for (;;) {
        while (w->q < w->end) {
            const uint32_t c = w->g->items[w->q++];
            if (c > w->i) {
                *j = c;
                return true;
            }
        }
        if (w->at[2] > w->hi[2])
            return false;
        if (++w->at[0] > w->hi[0]) {
            w->at[0] = w->lo[0];
            if (++w->at[1] > w->hi[1]) {
                w->at[1] = w->lo[1];
                if (++w->at[2] > w->hi[2])
                    return false;
            }
        }
        const size_t cell = dem_grid_index(w->g, w->at[0], w->at[1], w->at[2]);
        w->q = w->g->start[cell];
        w->end = w->g->start[cell + 1];
    }
}

#endif /* DEM_GRID_H */

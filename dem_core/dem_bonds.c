/* dem_bonds.c - the bonds' life: made once at creation between every pair of
 * spheres closer than the gap (stress free, strengths drawn from the seed),
 * retired to the broken list when the force pass finds them at a strength.
 * Broken bonds stay there for good, as contacts. */
#include <math.h>           /* sqrt */
#include <stdlib.h>         /* calloc, malloc */
#include "dem_grid.h"       /* dem_grid_t, the bond search */
#include "dem_internal.h"   /* struct dem, dem_force_blocks_make */
#include "dem_pairs.h"      /* dem_pairs_push, dem_pairs_move */
#include "lib/rng.h"        /* rng_t, the strength scatter */

/* Bonds between every pair closer than the gap, stress free, sorted by (i, j). */
int dem_bonds_make(dem_t *d, uint64_t seed)
{
    const dem_config_t *c = &d->cfg;
    dem_pairs_t *b = &d->bonds;
    const int kind = b->kind;
    if (dem_pairs_reserve(b, 4 * d->n + 16) != 0)
        return -1;
    if (c->bond_gap >= 0.0 && d->n > 1) {
        double lo[3], hi[3];
        dem_grid_bounds(d->n, d->x, d->y, d->z, lo, hi);
        dem_grid_t *g = &d->grid;
        if (dem_grid_build(g, d->n, d->x, d->y, d->z, lo, hi, d->r_max * (2.0 + 2.0 * c->bond_gap)) != 0)
            return -1;
        rng_t rng;
        rng_seed(&rng, seed ^ 0x626f6e6473ULL); /* "bonds": a stream apart from the packing's */
        for (size_t i = 0; i < d->n; i++) {
            const size_t run = b->n;
            dem_grid_walk_t w;
            dem_grid_walk_start(&w, g, i, d->x[i], d->y[i], d->z[i]);
            for (uint32_t j; dem_grid_walk_next(&w, &j);) {
                if (i >= d->nfree && d->group[i] == d->group[j])
                    continue;
                double ex = d->x[j] - d->x[i], ey = d->y[j] - d->y[i], ez = d->z[j] - d->z[i];
                double dist = sqrt(ex * ex + ey * ey + ez * ez);
                double rmin = d->r[i] < d->r[j] ? d->r[i] : d->r[j];
                if (dist - d->r[i] - d->r[j] > c->bond_gap * 0.5 * (d->r[i] + d->r[j]))
                    continue;
                const size_t k = dem_pairs_push(b, (uint32_t)i, j);
                if (k == SIZE_MAX)
                    return -1;
                b->rest[k] = dist;
                b->lever[k] = d->r[i] / (d->r[i] + d->r[j]);
                if (kind == DEM_PAIRS_PBOND)
                    b->pr[k] = c->pb_radius_mult * rmin;
            }
            dem_pairs_sort_run(b, run, b->n); /* each particle's run sorted by j */
        }
        /* Strengths and state once the order is final, so the draws follow it. */
        for (size_t k = 0; k < b->n; k++) {
            double mn = kind == DEM_PAIRS_PBOND ? c->pb_sigma_pa : c->nbond_n;
            double ms = kind == DEM_PAIRS_PBOND ? c->pb_tau_pa : c->sbond_n;
            if (c->strength_cov > 0.0) {
                /* Normal scatter, floored so that no bond is born broken. */
                double a = 1.0 + c->strength_cov * rng_normal_box_muller(&rng);
                double s = 1.0 + c->strength_cov * rng_normal_box_muller(&rng);
                mn *= a > 1e-3 ? a : 1e-3;
                ms *= s > 1e-3 ? s : 1e-3;
            }
            b->sn[k] = mn;
            b->ss[k] = ms;
            b->id[k] = (uint32_t)k;
            b->fsx[k] = b->fsy[k] = b->fsz[k] = 0.0;
            if (kind == DEM_PAIRS_PBOND)
                b->pfx[k] = b->pfy[k] = b->pfz[k] = b->mbx[k] = b->mby[k] = b->mbz[k] = b->mt[k] = 0.0;
        }
    }
    d->bonds_made = b->n;
    /* Who was ever bonded to whom (CSR over i), to keep them off the neighbour list. */
    d->adj_start = calloc(d->n + 1, sizeof *d->adj_start);
    d->adj = malloc((b->n ? b->n : 1) * sizeof *d->adj);
    if (d->adj_start == NULL || d->adj == NULL)
        return -1;
    for (size_t k = 0; k < b->n; k++) {
        d->adj_start[b->i[k] + 1]++;
        d->nbond[b->i[k]]++;
        d->nbond[b->j[k]]++;
    }
    for (size_t i = 0; i < d->n; i++)
        d->adj_start[i + 1] += d->adj_start[i];
    for (size_t k = 0; k < b->n; k++)
        d->adj[k] = b->j[k]; /* sorted by i already, so position k is its slot */
    /* The contact-bond pass works in blocks and sums runs; the parallel one does not. */
    if (kind == DEM_PAIRS_BOND && dem_force_blocks_make(d) != 0)
        return -1;
    d->scratch = aligned_alloc(64, (size_t)d->threads_max * DEM_OUT_STRIDE * DEM_BOND_BLOCK *
                                       sizeof *d->scratch);
    d->brk_cap = b->n + 1;
    d->brk_idx = malloc(d->brk_cap * sizeof *d->brk_idx);
    d->brk_mode = malloc(d->brk_cap * sizeof *d->brk_mode);
    if (d->brk_idx == NULL || d->brk_mode == NULL || d->scratch == NULL)
        return -1;
    return dem_pairs_reserve(&d->broken, b->n / 8 + 16);
}

/* Moves the bonds that broke this step to the broken list (they stay there as
 * contacts for good), largest index first so the swap-remove keeps the rest. */
void dem_bonds_retire(dem_t *d)
{
    dem_pairs_t *b = &d->bonds, *o = &d->broken;
    for (size_t q = d->nbrk; q-- > 0;) {
        const size_t m = dem_pairs_move(o, b, d->brk_idx[q]);
        if (m == SIZE_MAX)
            break; /* out of memory: the bond stays, already at zero strength below */
        o->t_break[m] = d->time;
        o->mode[m] = d->brk_mode[q];
        if (d->brk_mode[q] == 1)
            d->broken_tension++;
        else
            d->broken_shear++;
        d->nbond[o->i[m]]--;
        d->nbond[o->j[m]]--;
    }
    d->nbrk = 0;
}

/* dem_neigh.c - the Verlet list of unbonded pairs that may touch (see dem_internal.h).
 *
 * Candidates are the pairs closer than ri + rj + skin that were never bonded
 * (bonded pairs, intact or broken, have their own lists) and are not two members
 * of one rigid group. The list stays valid until some particle may have moved
 * half the skin (dem.c keeps that bound); the rebuild carries each surviving
 * pair's shear history over. */
#include "dem_internal.h"   /* struct dem, dem_pairs_t */

static int ever_bonded(const dem_t *d, uint32_t i, uint32_t j)
{
    for (uint32_t q = d->adj_start[i]; q < d->adj_start[i + 1]; q++)
        if (d->adj[q] == j)
            return 1;
    return 0;
}

int dem_neigh_build(dem_t *d)
{
    /* Every group member where its group has taken it (only the live ones move
     * each step), with no force until it is live again. */
    for (size_t i = d->nfree; i < d->n; i++) {
        int g = d->group[i];
        dem_force_clear(d, i);
        dem_member_follow(d, i, d->gv_last[g], d->gw_last[g]);
    }
    double lo[3], hi[3];
    dem_grid_bounds(d->n, d->x, d->y, d->z, lo, hi);
    const double reach_max = 2.0 * d->r_max + d->skin_m;
    if (dem_grid_build(&d->grid, d->n, d->x, d->y, d->z, lo, hi, reach_max) != 0)
        return -1;
    /* Built into the spare list; the old one is kept to carry the shear
     * history over, then the two swap (no allocation once both are large). */
    const dem_pairs_t *old = &d->nbr;
    dem_pairs_t *p = &d->nbr_spare;
    p->n = 0;
    if (p->cap < old->cap && dem_pairs_reserve(p, old->cap) != 0)
        return -1;
    const dem_grid_t *g = &d->grid;
    for (size_t i = 0; i < d->n; i++) {
        const size_t run = p->n;
        dem_grid_walk_t w;
        dem_grid_walk_start(&w, g, i, d->x[i], d->y[i], d->z[i]);
        for (uint32_t j; dem_grid_walk_next(&w, &j);) {
            if (i >= d->nfree && d->group[i] == d->group[j])
                continue; /* one rigid group (j > i is a member too) */
            double ex = d->x[j] - d->x[i], ey = d->y[j] - d->y[i], ez = d->z[j] - d->z[i];
            double rs = d->r[i] + d->r[j], reach = rs + d->skin_m;
            if (ex * ex + ey * ey + ez * ez >= reach * reach)
                continue;
            if (ever_bonded(d, (uint32_t)i, j))
                continue;
            const size_t k = dem_pairs_push(p, (uint32_t)i, j);
            if (k == SIZE_MAX)
                return -1;
            p->rest[k] = rs;
            p->lever[k] = d->r[i] / rs;
        }
        dem_pairs_sort_run(p, run, p->n); /* the run by j */
    }
    /* Both lists are sorted by (i, j): merge to carry the histories. */
    for (size_t a = 0, b = 0; a < p->n; a++) {
        p->fsx[a] = p->fsy[a] = p->fsz[a] = 0.0;
        while (b < old->n && (old->i[b] < p->i[a] || (old->i[b] == p->i[a] && old->j[b] < p->j[a])))
            b++;
        if (b < old->n && old->i[b] == p->i[a] && old->j[b] == p->j[a]) {
            p->fsx[a] = old->fsx[b];
            p->fsy[a] = old->fsy[b];
            p->fsz[a] = old->fsz[b];
        }
    }
    dem_pairs_t t = d->nbr;
    d->nbr = d->nbr_spare;
    d->nbr_spare = t;
    /* Group members that touch anything free move every step; the rest wait. */
    uint8_t *live = d->mark;
    for (size_t i = 0; i < d->n; i++)
        live[i] = 0;
    const dem_pairs_t *lists[3] = { &d->bonds, &d->broken, &d->nbr };
    for (int l = 0; l < 3; l++) {
        for (size_t k = 0; k < lists[l]->n; k++) {
            live[lists[l]->i[k]] = 1;
            live[lists[l]->j[k]] = 1;
        }
    }
    d->nkin_live = 0;
    for (size_t i = d->nfree; i < d->n; i++)
        if (live[i])
            d->kin_live[d->nkin_live++] = (uint32_t)i;
    /* Their records, for the vector bond pass (the kick-drift writes them from
     * the next step on; a member just come in touch has none yet). */
    for (size_t q = 0; q < d->nkin_live; q++)
        dem_force_records(d, d->kin_live[q], d->kin_live[q] + 1);
    d->travel_m = 0.0;
    d->rebuilds++;
    return 0;
}

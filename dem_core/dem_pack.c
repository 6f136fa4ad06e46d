/* dem_pack.c - random dense packing of the dumb-bell by radius expansion (see dem_pack.h). */
#include "dem_pack.h"
#include <math.h>       /* sqrt, asin, fabs, isfinite */
#include <stdio.h>      /* snprintf */
#include <stdlib.h>     /* calloc, malloc, free, qsort */
#include "dem_grid.h"   /* dem_grid_t, the pair search */
#include "lib/rng.h"    /* rng_t, reproducible draws */

dem_pack_config_t dem_pack_config_default(void)
{
    return (dem_pack_config_t){
        .radius_min_m = 0.43e-3,
        .radius_max_m = 0.5e-3,
        .porosity = 0.51,
        .overlap_tol = 1e-2,
        .overlap_jammed = 0.05,
        .max_iterations = 20000,
        .seed = 1,
    };
}

/* One quarter of the outline (x, y >= 0): the neck edge, the fillet arc, the end
 * edge and the end face. The other quarters are its mirror images. */
typedef struct {
    double a;       /* half the neck length: where the fillet starts */
    double hn, he;  /* half widths of neck and ends */
    double r;       /* fillet radius; its centre is (a, hn + r) */
    double lf;      /* fillet length along x */
    double le;      /* half the overall length */
    double ux, uy;  /* unit vector from the arc's centre to its far end */
} outline_t;

static outline_t outline_of(const dumbbell_t *g)
{
    outline_t o = {
        .a = 0.5 * g->neck_length_m,
        .hn = 0.5 * g->neck_width_m,
        .he = 0.5 * g->end_width_m,
        .r = g->fillet_radius_m,
        .lf = dumbbell_fillet_length(g),
        .le = 0.5 * g->length_m,
    };
    o.ux = o.lf / o.r;
    o.uy = (o.he - (o.hn + o.r)) / o.r;
    return o;
}

/* A piece's nearest point to the query, and its inward normal there. */
typedef struct {
    double x, y, nx, ny;
} piece_t;

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

static int outline_inside(const outline_t *o, double X, double Y)
{
    if (X > o->le || Y > o->he)
        return 0;
    if (X <= o->a)
        return Y <= o->hn;
    if (X < o->a + o->lf) {
        double dx = X - o->a, dy = Y - (o->hn + o->r);
        return dx * dx + dy * dy >= o->r * o->r;
    }
    return 1;
}

/* Signed distance from (X, Y) in the first quarter to the outline (positive
 * inside) and the nearest boundary point (qx, qy) with the inward normal there. */
static double outline_distance(const outline_t *o, double X, double Y, double *qx, double *qy,
                               double *nx, double *ny)
{
    double best = INFINITY;
    /* Each piece: its nearest point and its inward normal. */
    piece_t c[4];
    int nc = 0;
    c[nc++] = (piece_t){ clampd(X, 0.0, o->a), o->hn, 0.0, -1.0 };
    double cx = o->a, cy = o->hn + o->r, px = X - cx, py = Y - cy;
    double pr = sqrt(px * px + py * py);
    /* Inside the arc's sector: counterclockwise from straight down to (ux, uy). */
    if (pr > 0.0 && px >= 0.0 && px * o->uy - py * o->ux >= 0.0)
        c[nc++] = (piece_t){ cx + o->r * px / pr, cy + o->r * py / pr, px / pr, py / pr };
    c[nc++] = (piece_t){ clampd(X, o->a + o->lf, o->le), o->he, 0.0, -1.0 };
    c[nc++] = (piece_t){ o->le, clampd(Y, 0.0, o->he), -1.0, 0.0 };
    int k = 0;
    for (int i = 0; i < nc; i++) {
        double ex = X - c[i].x, ey = Y - c[i].y, d = sqrt(ex * ex + ey * ey);
        if (d < best) {
            best = d;
            k = i;
        }
    }
    int in = outline_inside(o, X, Y);
    *qx = c[k].x;
    *qy = c[k].y;
    /* Towards the point where it is clear of the boundary (this also handles the
     * corners); the piece's own normal where the point sits on it. */
    if (best > 1e-15) {
        double s = in ? 1.0 : -1.0;
        *nx = s * (X - c[k].x) / best;
        *ny = s * (Y - c[k].y) / best;
    } else {
        *nx = c[k].nx;
        *ny = c[k].ny;
    }
    return in ? best : -best;
}

double dem_dumbbell_volume(const dumbbell_t *g)
{
    outline_t o = outline_of(g);
    /* Quarter area: neck, fillet (under the arc y = hn + r - sqrt(r^2 - u^2)), end. */
    double lf = o.lf, r = o.r;
    double arc = 0.5 * (lf * sqrt(r * r - lf * lf) + r * r * asin(lf / r));
    double quarter = o.a * o.hn + (o.hn + r) * lf - arc + (o.le - o.a - lf) * o.he;
    return 4.0 * quarter * g->thickness_m;
}

double dem_dumbbell_depth(const dumbbell_t *g, double x, double y, double z)
{
    outline_t o = outline_of(g);
    double qx, qy, nx, ny;
    double d = outline_distance(&o, fabs(x), fabs(y), &qx, &qy, &nx, &ny);
    double dz = 0.5 * g->thickness_m - fabs(z);
    return d < dz ? d : dz;
}

/* Moves a sphere of radius rho at (x, y, z) to where it fits inside. */
static void keep_inside(const outline_t *o, double t2, double rho, double *x, double *y, double *z)
{
    double zmax = t2 - rho;
    *z = clampd(*z, -zmax, zmax);
    double sx = *x < 0.0 ? -1.0 : 1.0, sy = *y < 0.0 ? -1.0 : 1.0;
    double X = fabs(*x), Y = fabs(*y);
    /* Twice: a push off one piece can land near another at a corner. */
    for (int pass = 0; pass < 2; pass++) {
        double qx, qy, nx, ny;
        double d = outline_distance(o, X, Y, &qx, &qy, &nx, &ny);
        if (d >= rho)
            break;
        X = qx + rho * nx;
        Y = qy + rho * ny;
    }
    *x = sx * X;
    *y = sy * Y;
}

static const double *sort_key; /* qsort has no context argument in C11 */

static int by_key(const void *a, const void *b)
{
    double ka = sort_key[*(const uint32_t *)a], kb = sort_key[*(const uint32_t *)b];
    return (ka > kb) - (ka < kb);
}

void dem_packing_free(dem_packing_t *p)
{
    free(p->x);
    free(p->y);
    free(p->z);
    free(p->r);
    *p = (dem_packing_t){ 0 };
}

static int check_config(const dumbbell_t *g, const dem_pack_config_t *c, char *err, size_t len)
{
    if (dumbbell_check(g, err, len) != 0)
        return -1;
    if (!(c->radius_min_m > 0.0) || !isfinite(c->radius_max_m) || !(c->radius_max_m >= c->radius_min_m)) {
        snprintf(err, len, "particle radii must be positive with min <= max (got %g-%g mm)",
                 c->radius_min_m * 1e3, c->radius_max_m * 1e3);
        return -1;
    }
    if (2.0 * c->radius_max_m > g->thickness_m) {
        snprintf(err, len, "particle radius %g mm does not fit the %g mm thickness (diameter %g mm)",
                 c->radius_max_m * 1e3, g->thickness_m * 1e3, 2e3 * c->radius_max_m);
        return -1;
    }
    if (2.0 * c->radius_max_m > g->neck_width_m) {
        snprintf(err, len, "particle radius %g mm does not fit the %g mm neck width",
                 c->radius_max_m * 1e3, g->neck_width_m * 1e3);
        return -1;
    }
    if (!(c->porosity > 0.0 && c->porosity < 1.0)) {
        snprintf(err, len, "porosity must be inside (0, 1) (got %g)", c->porosity);
        return -1;
    }
    if (!(c->overlap_tol > 0.0 && c->overlap_tol < 1.0) || c->max_iterations < 1 ||
        !(c->overlap_jammed >= 0.0 && c->overlap_jammed < 1.0)) {
        snprintf(err, len, "packing tolerances must be in (0, 1) and iterations >= 1");
        return -1;
    }
    return 0;
}

int dem_pack_dumbbell(const dumbbell_t *g, const dem_pack_config_t *cfg, dem_packing_t *out,
                      char *err, size_t err_len)
{
    *out = (dem_packing_t){ 0 };
    if (check_config(g, cfg, err, err_len) != 0)
        return -1;
    const double volume = dem_dumbbell_volume(g), solid = (1.0 - cfg->porosity) * volume;
    const double rmin = cfg->radius_min_m, rmax = cfg->radius_max_m;
    const double rmean3 = (rmax == rmin) ? rmin * rmin * rmin
        : (rmax * rmax * rmax * rmax - rmin * rmin * rmin * rmin) / (4.0 * (rmax - rmin));
    const double expect_n = solid / (4.18879020478639 * rmean3);
    if (expect_n > 2e7) {
        snprintf(err, err_len, "%.3g particles is more than this packing handles (2e7)", expect_n);
        return -1;
    }
    size_t cap = (size_t)(expect_n * 1.2) + 16, n = 0;
    double *x = malloc(cap * sizeof *x), *y = malloc(cap * sizeof *y);
    double *z = malloc(cap * sizeof *z), *r = malloc(cap * sizeof *r);
    double *dx = calloc(3 * cap, sizeof *dx);
    uint32_t *perm = malloc(cap * sizeof *perm);
    dem_grid_t grid = { 0 };
    int rc = -1;
    if (!x || !y || !z || !r || !dx || !perm) {
        snprintf(err, err_len, "out of memory for %zu particles", cap);
        goto done;
    }
    rng_t rng;
    rng_seed(&rng, cfg->seed);
    const outline_t o = outline_of(g);
    const double t2 = 0.5 * g->thickness_m;
    /* Radii first, until the solid volume is reached (the last sphere decides by
     * whichever count lands nearer the target). */
    double vol = 0.0;
    while (vol < solid) {
        if (n == cap) {
            snprintf(err, err_len, "particle count overran its estimate");
            goto done;
        }
        double ri = rmin + (rmax - rmin) * rng_uniform(&rng);
        double vi = 4.18879020478639 * ri * ri * ri;
        if (vol + vi - solid > solid - vol)
            break;
        r[n++] = ri;
        vol += vi;
    }
    for (size_t i = 0; i < n; i++) {
        double X, Y;
        do {
            X = (2.0 * rng_uniform(&rng) - 1.0) * o.le;
            Y = (2.0 * rng_uniform(&rng) - 1.0) * o.he;
        } while (!outline_inside(&o, fabs(X), fabs(Y)));
        x[i] = X;
        y[i] = Y;
        z[i] = (2.0 * rng_uniform(&rng) - 1.0) * t2;
        keep_inside(&o, t2, r[i], &x[i], &y[i], &z[i]);
    }
    const double lo[3] = { -o.le, -o.he, -t2 }, hi[3] = { o.le, o.he, t2 };
    /* FIRE (Bitzek et al. 2006) on the overlap energy U = sum 1/2 overlap^2 over
     * pairs and walls, with unit masses: a damped descent that reaches the
     * overlap-free state where one exists and stalls at jamming where it does
     * not. Pairs come from a Verlet list with a skin, rebuilt when a particle
     * has moved half the skin; no step moves a particle more than a tenth of
     * the smallest radius, so the list stays valid. */
    const double skin = 0.3 * rmax, step_cap = 0.1 * rmin;
    double dt = 0.05, alpha = 0.1, max_ov = INFINITY;
    int positive = 0, it;
    size_t npair = 0, pair_cap = 0;
    uint32_t *pairs = NULL;
    double *vel = calloc(3 * n, sizeof *vel), *ref = malloc(3 * n * sizeof *ref);
    if (vel == NULL || ref == NULL) {
        free(vel);
        free(ref);
        snprintf(err, err_len, "out of memory for the packing");
        goto done;
    }
    int rebuild = 1;
    /* A packing that cannot reach the porosity jams: its largest overlap stops
     * shrinking. Give up once it has not fallen by a tenth in 2000 sweeps. */
    double best_ov = INFINITY;
    int best_it = 0;
    for (it = 0; it < cfg->max_iterations; it++) {
        if (rebuild) {
            if (dem_grid_build(&grid, n, x, y, z, lo, hi, 2.0 * rmax + skin) != 0)
                goto oom;
            npair = 0;
            for (size_t i = 0; i < n; i++) {
                ref[3 * i] = x[i];
                ref[3 * i + 1] = y[i];
                ref[3 * i + 2] = z[i];
                dem_grid_walk_t w;
                dem_grid_walk_start(&w, &grid, i, x[i], y[i], z[i]);
                for (uint32_t j; dem_grid_walk_next(&w, &j);) {
                    double ex = x[j] - x[i], ey = y[j] - y[i], ez = z[j] - z[i];
                    double reach = r[i] + r[j] + skin;
                    if (ex * ex + ey * ey + ez * ez >= reach * reach)
                        continue;
                    if (npair == pair_cap) {
                        size_t nc = pair_cap ? 2 * pair_cap : 8 * n + 64;
                        uint32_t *np = realloc(pairs, 2 * nc * sizeof *pairs);
                        if (np == NULL)
                            goto oom;
                        pairs = np;
                        pair_cap = nc;
                    }
                    pairs[2 * npair] = (uint32_t)i;
                    pairs[2 * npair + 1] = j;
                    npair++;
                }
            }
            rebuild = 0;
        }
        /* Forces: minus the gradient of U (dx holds them). */
        for (size_t k = 0; k < 3 * n; k++)
            dx[k] = 0.0;
        max_ov = 0.0;
        for (size_t p = 0; p < npair; p++) {
            uint32_t i = pairs[2 * p], j = pairs[2 * p + 1];
            double ex = x[j] - x[i], ey = y[j] - y[i], ez = z[j] - z[i];
            double d2 = ex * ex + ey * ey + ez * ez, reach = r[i] + r[j];
            if (d2 >= reach * reach)
                continue;
            double d = sqrt(d2), ov = reach - d;
            double rel = ov / (r[i] < r[j] ? r[i] : r[j]);
            if (rel > max_ov)
                max_ov = rel;
            double f = d > 0.0 ? ov / d : 0.0;
            if (d == 0.0) { /* coincident centres part along x */
                ex = 1.0;
                f = ov;
            }
            dx[3 * i] -= f * ex;
            dx[3 * i + 1] -= f * ey;
            dx[3 * i + 2] -= f * ez;
            dx[3 * j] += f * ex;
            dx[3 * j + 1] += f * ey;
            dx[3 * j + 2] += f * ez;
        }
        for (size_t i = 0; i < n; i++) {
            double qx, qy, nx, ny, X = fabs(x[i]), Y = fabs(y[i]);
            double d = outline_distance(&o, X, Y, &qx, &qy, &nx, &ny), ov = r[i] - d;
            if (ov > 0.0) {
                dx[3 * i] += ov * nx * (x[i] < 0.0 ? -1.0 : 1.0);
                dx[3 * i + 1] += ov * ny * (y[i] < 0.0 ? -1.0 : 1.0);
                if (ov / r[i] > max_ov)
                    max_ov = ov / r[i];
            }
            double ovz = r[i] - (t2 - fabs(z[i]));
            if (ovz > 0.0) {
                dx[3 * i + 2] += z[i] < 0.0 ? ovz : -ovz;
                if (ovz / r[i] > max_ov)
                    max_ov = ovz / r[i];
            }
        }
        if (max_ov <= cfg->overlap_tol)
            break;
        if (max_ov < 0.9 * best_ov) {
            best_ov = max_ov;
            best_it = it;
        } else if (it - best_it > 2000) {
            break;
        }
        /* FIRE: steer the velocity towards the force while going downhill,
         * stop dead and shorten the step when going uphill. */
        double pw = 0.0, vv = 0.0, ff = 0.0;
        for (size_t k = 0; k < 3 * n; k++) {
            vel[k] += dt * dx[k];
            pw += vel[k] * dx[k];
            vv += vel[k] * vel[k];
            ff += dx[k] * dx[k];
        }
        if (pw > 0.0) {
            double mix = ff > 0.0 ? alpha * sqrt(vv / ff) : 0.0;
            for (size_t k = 0; k < 3 * n; k++)
                vel[k] = (1.0 - alpha) * vel[k] + mix * dx[k];
            if (++positive > 5) {
                dt = dt * 1.1 < 0.2 ? dt * 1.1 : 0.2;
                alpha *= 0.99;
            }
        } else {
            for (size_t k = 0; k < 3 * n; k++)
                vel[k] = 0.0;
            dt *= 0.5;
            alpha = 0.1;
            positive = 0;
        }
        double moved = 0.0;
        for (size_t i = 0; i < n; i++) {
            double sx = dt * vel[3 * i], sy = dt * vel[3 * i + 1], sz = dt * vel[3 * i + 2];
            double len = sqrt(sx * sx + sy * sy + sz * sz);
            if (len > step_cap) {
                double c = step_cap / len;
                sx *= c;
                sy *= c;
                sz *= c;
            }
            x[i] += sx;
            y[i] += sy;
            z[i] += sz;
            double mx = x[i] - ref[3 * i], my = y[i] - ref[3 * i + 1], mz = z[i] - ref[3 * i + 2];
            double m2 = mx * mx + my * my + mz * mz;
            if (m2 > moved)
                moved = m2;
        }
        if (4.0 * moved > skin * skin)
            rebuild = 1;
    }
    free(vel);
    free(ref);
    free(pairs);
    if (0) {
oom:
        free(vel);
        free(ref);
        free(pairs);
        snprintf(err, err_len, "out of memory for the packing");
        goto done;
    }
    if (!(max_ov <= cfg->overlap_tol) && !(max_ov <= cfg->overlap_jammed)) {
        snprintf(err, err_len,
                 "porosity %g is too dense for %g-%g mm spheres in this %g mm thick specimen: "
                 "the packing jammed with overlaps of %.2g of a radius after %d sweeps "
                 "(raise the porosity)",
                 cfg->porosity, rmin * 1e3, rmax * 1e3, g->thickness_m * 1e3, max_ov, it);
        goto done;
    }
    /* Sorted along the specimen, neighbours are near each other in memory. */
    for (size_t i = 0; i < n; i++)
        perm[i] = (uint32_t)i;
    sort_key = x;
    qsort(perm, n, sizeof *perm, by_key);
    double *arrays[4] = { x, y, z, r };
    for (int a = 0; a < 4; a++) {
        for (size_t i = 0; i < n; i++)
            dx[i] = arrays[a][perm[i]];
        for (size_t i = 0; i < n; i++)
            arrays[a][i] = dx[i];
    }
    out->n = n;
    out->x = x;
    out->y = y;
    out->z = z;
    out->r = r;
    out->porosity = 1.0 - vol / volume;
    out->max_overlap = max_ov;
    out->iterations = it + 1;
    x = y = z = r = NULL;
    rc = 0;
done:
    free(x);
    free(y);
    free(z);
    free(r);
    free(dx);
    free(perm);
    dem_grid_free(&grid);
    return rc;
}

/* dem.c - the bonded-particle model's life and its public API (see dem.h):
 * building it, stepping it, probing and reading it. The work of a step is the
 * other files': dem_integrate.c, dem_force.c, dem_bonds.c, dem_neigh.c. */
#include "dem.h"
#include <math.h>           /* sqrt, fabs, isfinite */
#include <stdio.h>          /* snprintf */
#include <stdlib.h>         /* calloc, malloc, free */
#include <string.h>         /* memset, memcpy */
#include "dem_grid.h"       /* dem_grid_free */
#include "dem_internal.h"   /* struct dem, the kernels */
#include "dem_pairs.h"      /* dem_pairs_t */
#ifdef _OPENMP
#include <omp.h>            /* omp_get_num_procs */
#endif

#define PI 3.14159265358979323846

dem_config_t dem_config_default(void)
{
    return (dem_config_t){
        .kn_n_per_m = 1.5e6,
        .ks_n_per_m = 1.0e6,
        .friction = 1.0,
        .bond_model = DEM_BOND_CONTACT,
        .bond_gap = 1.0,
        .nbond_n = 10.0,
        .sbond_n = 10.0,
        .pb_radius_mult = 1.0,
        .pb_kn_pa_per_m = 1.9e12,
        .pb_ks_pa_per_m = 1.27e12,
        .pb_sigma_pa = 12.7e6,
        .pb_tau_pa = 12.7e6,
        .strength_cov = 0.0,
        .density_kg_per_m3 = 753.0,
        .mass_scale = 1.0,
        .damping = 0.7,
        .dt_safety = 0.8,
        .dt_s = 0.0,
        .skin = 0.1,
        .threads = 1,
    };
}

int dem_config_check(const dem_config_t *c, char *err, size_t len)
{
    const struct { const char *name; double v; } pos[] = {
        { "normal contact stiffness kn (N/m)", c->kn_n_per_m },
        { "shear contact stiffness ks (N/m)", c->ks_n_per_m },
        { "particle density (kg/m3)", c->density_kg_per_m3 },
        { "mass scale", c->mass_scale },
        { "time step safety factor", c->dt_safety },
        { "neighbour skin", c->skin },
    };
    for (size_t k = 0; k < sizeof pos / sizeof pos[0]; k++) {
        if (!(pos[k].v > 0.0) || !isfinite(pos[k].v)) {
            snprintf(err, len, "%s must be positive (got %g)", pos[k].name, pos[k].v);
            return -1;
        }
    }
    if (c->bond_model == DEM_BOND_CONTACT) {
        if (!(c->nbond_n > 0.0) || !(c->sbond_n > 0.0) || !isfinite(c->nbond_n) ||
            !isfinite(c->sbond_n)) {
            snprintf(err, len, "contact bond strengths must be positive (got n-bond %g N, s-bond %g N)",
                     c->nbond_n, c->sbond_n);
            return -1;
        }
    } else if (c->bond_model == DEM_BOND_PARALLEL) {
        const struct { const char *name; double v; } pb[] = {
            { "parallel bond radius multiplier", c->pb_radius_mult },
            { "parallel bond normal stiffness (Pa/m)", c->pb_kn_pa_per_m },
            { "parallel bond shear stiffness (Pa/m)", c->pb_ks_pa_per_m },
            { "parallel bond tensile strength (Pa)", c->pb_sigma_pa },
            { "parallel bond shear strength (Pa)", c->pb_tau_pa },
        };
        for (size_t k = 0; k < sizeof pb / sizeof pb[0]; k++) {
            if (!(pb[k].v > 0.0) || !isfinite(pb[k].v)) {
                snprintf(err, len, "%s must be positive (got %g)", pb[k].name, pb[k].v);
                return -1;
            }
        }
    } else {
        snprintf(err, len, "bond model must be 0 (contact bond) or 1 (parallel bond), got %d",
                 (int)c->bond_model);
        return -1;
    }
    if (!(c->friction >= 0.0) || !isfinite(c->friction)) {
        snprintf(err, len, "friction coefficient must be >= 0 (got %g)", c->friction);
        return -1;
    }
    if (!(c->damping >= 0.0 && c->damping < 1.0)) {
        snprintf(err, len, "local damping must be in [0, 1) (got %g)", c->damping);
        return -1;
    }
    if (c->dt_safety > 1.0) {
        snprintf(err, len, "time step safety factor must be at most 1 (got %g)", c->dt_safety);
        return -1;
    }
    if (c->mass_scale < 1.0) {
        snprintf(err, len, "mass scale must be >= 1 (got %g): scaling makes masses heavier",
                 c->mass_scale);
        return -1;
    }
    if (!isfinite(c->bond_gap) || c->bond_gap > 2.0) {
        snprintf(err, len, "bond gap must be at most 2 mean radii (got %g)", c->bond_gap);
        return -1;
    }
    if (!(c->strength_cov >= 0.0 && c->strength_cov <= 1.0)) {
        snprintf(err, len, "bond strength scatter must be in [0, 1] (got %g)", c->strength_cov);
        return -1;
    }
    if (c->threads < 0 || c->threads > DEM_MAX_THREADS) {
        snprintf(err, len, "threads must be 0 (all cores) to %d (got %d)", DEM_MAX_THREADS,
                 c->threads);
        return -1;
    }
    if (!(c->dt_s >= 0.0) || !isfinite(c->dt_s)) {
        snprintf(err, len, "fixed time step must be >= 0 (got %g)", c->dt_s);
        return -1;
    }
    return 0;
}

void dem_destroy(dem_t *d)
{
    if (d == NULL)
        return;
    double *arrays[] = { d->x, d->y, d->z, d->vx, d->vy, d->vz, d->wx, d->wy, d->wz,
                         d->f, d->r, d->inv_m, d->inv_i, d->mass_real, d->x0, d->y0, d->z0 };
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++)
        free(arrays[k]);
    free(d->dref_w);
    free(d->ke_term);
    free(d->group);
    free(d->orig);
    free(d->slot);
    free(d->nbond);
    free(d->mark);
    free(d->kin_live);
    free(d->adj_start);
    free(d->adj);
    free(d->brk_idx);
    free(d->brk_mode);
    free(d->scratch);
    free(d->tslot);
    free(d->ps);
    dem_force_blocks_free(d);
    dem_pairs_free(&d->bonds);
    dem_pairs_free(&d->broken);
    dem_pairs_free(&d->nbr);
    dem_pairs_free(&d->nbr_spare);
    dem_grid_free(&d->grid);
    free(d);
}

/* Per-particle critical steps from the bonds' stiffness (PFC's estimate: the
 * translational sum of the larger of the springs, the rotational sum of shear
 * stiffness times lever squared plus the bond's own moment stiffness). A free
 * particle without bonds is given one contact's worth. */
static double critical_dt_at_unit_scale(const dem_t *d)
{
    const dem_config_t *c = &d->cfg;
    double *kt = calloc(d->n, sizeof *kt), *kr = calloc(d->n, sizeof *kr);
    double best = INFINITY;
    if (kt == NULL || kr == NULL)
        goto done;
    const double kmax = c->kn_n_per_m > c->ks_n_per_m ? c->kn_n_per_m : c->ks_n_per_m;
    const dem_pairs_t *b = &d->bonds;
    for (size_t k = 0; k < b->n; k++) {
        uint32_t i = b->i[k], j = b->j[k];
        double t = kmax, ri = d->r[i], rj = d->r[j];
        double rot_i = c->ks_n_per_m * ri * ri, rot_j = c->ks_n_per_m * rj * rj;
        if (c->bond_model == DEM_BOND_PARALLEL) {
            double R = b->pr[k], A = PI * R * R, I = 0.25 * PI * R * R * R * R;
            double kn_b = c->pb_kn_pa_per_m, ks_b = c->pb_ks_pa_per_m;
            t += (kn_b > ks_b ? kn_b : ks_b) * A;
            double m = kn_b * I > ks_b * 2.0 * I ? kn_b * I : ks_b * 2.0 * I;
            rot_i += ks_b * A * ri * ri + m;
            rot_j += ks_b * A * rj * rj + m;
        }
        kt[i] += t;
        kt[j] += t;
        kr[i] += rot_i;
        kr[j] += rot_j;
    }
    for (size_t i = 0; i < d->nfree; i++) {
        double m = d->mass_real[i], inertia = 0.4 * m * d->r[i] * d->r[i];
        double t = kt[i] > 0.0 ? kt[i] : kmax;
        double rot = kr[i] > 0.0 ? kr[i] : c->ks_n_per_m * d->r[i] * d->r[i];
        double dt_t = sqrt(m / t), dt_r = sqrt(inertia / rot);
        double dti = dt_t < dt_r ? dt_t : dt_r;
        best = dti < best ? dti : best;
    }
done:
    free(kt);
    free(kr);
    return best;
}

static void apply_mass_scale(dem_t *d)
{
    for (size_t i = 0; i < d->n; i++) {
        double m = d->cfg.mass_scale * d->mass_real[i];
        d->inv_m[i] = 1.0 / m;
        d->inv_i[i] = 1.0 / (0.4 * m * d->r[i] * d->r[i]);
    }
    if (d->cfg.dt_s > 0.0)
        d->dt = d->cfg.dt_s;
    else
        d->dt = d->cfg.dt_safety * sqrt(d->cfg.mass_scale) * d->dt_crit1;
}

static void compute_forces(dem_t *d, bool energy);

dem_t *dem_create(const dem_config_t *cfg, const dem_input_t *in, uint64_t seed, char *err,
                  size_t err_len)
{
    if (dem_config_check(cfg, err, err_len) != 0)
        return NULL;
    if (in == NULL || in->n == 0 || in->x == NULL || in->y == NULL || in->z == NULL ||
        in->r == NULL || in->group == NULL) {
        snprintf(err, err_len, "no particles to build the model from");
        return NULL;
    }
    if (in->n > UINT32_MAX / 2) {
        snprintf(err, err_len, "%zu particles is more than the model indexes", in->n);
        return NULL;
    }
    for (size_t i = 0; i < in->n; i++) {
        if (!isfinite(in->x[i]) || !isfinite(in->y[i]) || !isfinite(in->z[i]) ||
            !(in->r[i] > 0.0) || !isfinite(in->r[i])) {
            snprintf(err, err_len, "particle %zu has a bad position or radius", i);
            return NULL;
        }
        if (in->group[i] != DEM_FREE && (in->group[i] < 0 || in->group[i] >= DEM_MAX_GROUPS)) {
            snprintf(err, err_len, "particle %zu is in group %d (groups are 0..%d)", i,
                     in->group[i], DEM_MAX_GROUPS - 1);
            return NULL;
        }
    }
    dem_simd_t path;
    if (dem_simd_from_env(&path, err, err_len) != 0)
        return NULL;
    dem_t *d = aligned_alloc(_Alignof(dem_t), sizeof *d); /* lines of their own */
    if (d == NULL)
        goto oom;
    memset(d, 0, sizeof *d);
    d->cfg = *cfg;
    d->path = path;
    dem_pairs_init(&d->bonds, cfg->bond_model == DEM_BOND_PARALLEL ? DEM_PAIRS_PBOND : DEM_PAIRS_BOND);
    dem_pairs_init(&d->broken, DEM_PAIRS_BROKEN);
    dem_pairs_init(&d->nbr, DEM_PAIRS_CONTACT);
    dem_pairs_init(&d->nbr_spare, DEM_PAIRS_CONTACT);
    d->threads_max = cfg->threads > 0 ? cfg->threads : dem_threads_available();
    d->slab_blocks = 1; /* until the contact bonds' blocks are made */
    d->adapt.on = cfg->threads == 0 && d->threads_max > 1;
    /* Automatic: a short first window on one thread (safe on a busy machine),
     * then a try on all, cut short if they crawl. */
    d->threads = d->adapt.on ? 1 : d->threads_max;
    d->adapt.trying = true;
    d->adapt.use_steps = ADAPT_USE_STEPS;
    const size_t n = in->n;
    d->n = n;
    double **arrays[] = { &d->x, &d->y, &d->z, &d->vx, &d->vy, &d->vz, &d->wx, &d->wy, &d->wz,
                          &d->r, &d->inv_m, &d->inv_i, &d->mass_real, &d->x0, &d->y0, &d->z0 };
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++)
        if ((*arrays[k] = calloc(n, sizeof(double))) == NULL)
            goto oom;
    d->group = calloc(n, sizeof *d->group);
    d->orig = calloc(n, sizeof *d->orig);
    d->slot = calloc(n, sizeof *d->slot);
    d->nbond = calloc(n, sizeof *d->nbond);
    d->mark = calloc(n, sizeof *d->mark);
    d->kin_live = calloc(n, sizeof *d->kin_live);
    d->tslot = aligned_alloc(64, (size_t)d->threads_max * sizeof *d->tslot);
    d->ps = aligned_alloc(64, DEM_PS_STRIDE * sizeof(double) * (n ? n : 1));
    d->f = aligned_alloc(64, DEM_F_STRIDE * sizeof(double) * (n ? n : 1));
    d->dref_w = calloc(n, sizeof *d->dref_w); /* 0: damping from rest until told */
    d->ke_term = calloc(n, sizeof *d->ke_term);
    if (!d->group || !d->orig || !d->slot || !d->nbond || !d->mark || !d->kin_live || !d->ps ||
        !d->f || !d->dref_w || !d->ke_term || !d->tslot)
        goto oom;
    memset(d->f, 0, DEM_F_STRIDE * sizeof(double) * n);
    /* Free particles first, then each group's members; input order within each. */
    size_t at = 0;
    for (int g = -1; g < DEM_MAX_GROUPS; g++) {
        if (g >= 0)
            d->gstart[g] = at;
        for (size_t i = 0; i < n; i++) {
            if (in->group[i] != g)
                continue;
            d->orig[at] = (uint32_t)i;
            d->slot[i] = (uint32_t)at;
            d->x[at] = in->x[i];
            d->y[at] = in->y[i];
            d->z[at] = in->z[i];
            d->r[at] = in->r[i];
            d->group[at] = (int8_t)g;
            at++;
        }
        if (g < 0)
            d->nfree = at;
    }
    d->gstart[DEM_MAX_GROUPS] = at;
    double rsum = 0.0;
    for (size_t i = 0; i < n; i++) {
        d->mass_real[i] = cfg->density_kg_per_m3 * 4.0 / 3.0 * PI * d->r[i] * d->r[i] * d->r[i];
        d->r_max = d->r[i] > d->r_max ? d->r[i] : d->r_max;
        rsum += d->r[i];
        if (i >= d->nfree) {
            d->x0[i - d->nfree] = d->x[i];
            d->y0[i - d->nfree] = d->y[i];
            d->z0[i - d->nfree] = d->z[i];
        }
    }
    d->skin_m = cfg->skin * rsum / (double)n;
    if (dem_bonds_make(d, seed) != 0)
        goto oom;
    d->dt_crit1 = critical_dt_at_unit_scale(d);
    if (!(d->dt_crit1 > 0.0) || (!(d->dt_crit1 < INFINITY) && !(cfg->dt_s > 0.0))) {
        snprintf(err, err_len, "a model without free particles needs a fixed time step");
        dem_destroy(d);
        return NULL;
    }
    apply_mass_scale(d);
    if (dem_neigh_build(d) != 0)
        goto oom;
    dem_force_records(d, 0, d->nfree); /* after this, each kick-drift writes them */
    compute_forces(d, false); /* zero but for packing contacts */
    return d;
oom:
    snprintf(err, err_len, "out of memory for a model of %zu particles", in->n);
    dem_destroy(d);
    return NULL;
}

int dem_set_mass_scale(dem_t *d, double mass_scale, char *err, size_t err_len)
{
    if (!(mass_scale >= 1.0) || !isfinite(mass_scale)) {
        snprintf(err, err_len, "mass scale must be >= 1 (got %g)", mass_scale);
        return -1;
    }
    d->cfg.mass_scale = mass_scale;
    apply_mass_scale(d);
    return 0;
}

double dem_critical_dt(const dem_t *d)
{
    return sqrt(d->cfg.mass_scale) * d->dt_crit1;
}

double dem_dt(const dem_t *d)
{
    return d->dt;
}

int dem_set_dt(dem_t *d, double dt_s, char *err, size_t err_len)
{
    if (!(dt_s > 0.0) || dt_s > dem_critical_dt(d)) {
        snprintf(err, err_len, "time step %g s must be positive and at most the critical %g s",
                 dt_s, dem_critical_dt(d));
        return -1;
    }
    d->dt = dt_s;
    return 0;
}

void dem_group_set_motion(dem_t *d, int g, const double vel[3], const double spin[3])
{
    if (g < 0 || g >= DEM_MAX_GROUPS)
        return;
    for (int k = 0; k < 3; k++) {
        d->gv[g][k] = vel ? vel[k] : 0.0;
        d->gw[g][k] = spin ? spin[k] : 0.0;
    }
}

void dem_group_displacement(const dem_t *d, int g, double u[3])
{
    for (int k = 0; k < 3; k++)
        u[k] = (g >= 0 && g < DEM_MAX_GROUPS) ? d->grp[g].gu[k] : 0.0;
}

void dem_group_force(const dem_t *d, int g, double f[3])
{
    for (int k = 0; k < 3; k++)
        f[k] = (g >= 0 && g < DEM_MAX_GROUPS) ? d->grp[g].gf[k] : 0.0;
}

void dem_group_force_mean(const dem_t *d, int g, double f[3])
{
    for (int k = 0; k < 3; k++)
        f[k] = (g >= 0 && g < DEM_MAX_GROUPS && d->gf_steps > 0)
                   ? d->grp[g].gf_sum[k] / (double)d->gf_steps : 0.0;
}

void dem_group_force_reset(dem_t *d)
{
    for (int g = 0; g < DEM_MAX_GROUPS; g++)
        memset(d->grp[g].gf_sum, 0, sizeof d->grp[g].gf_sum);
    d->gf_steps = 0;
}

int dem_set_damping_reference(dem_t *d, int a, int b, const double *w, char *err, size_t err_len)
{
    if (w == NULL) {
        memset(d->dref_w, 0, d->nfree * sizeof *d->dref_w);
        d->dref_a = d->dref_b = 0;
        return 0;
    }
    if (a < 0 || a >= DEM_MAX_GROUPS || b < 0 || b >= DEM_MAX_GROUPS) {
        snprintf(err, err_len, "damping reference groups must be 0..%d", DEM_MAX_GROUPS - 1);
        return -1;
    }
    for (size_t i = 0; i < d->nfree; i++) {
        double v = w[d->orig[i]];
        if (!(v >= 0.0 && v <= 1.0)) {
            snprintf(err, err_len, "damping reference weight of particle %u is %g (must be 0..1)",
                     d->orig[i], v);
            memset(d->dref_w, 0, d->nfree * sizeof *d->dref_w);
            return -1;
        }
        d->dref_w[i] = v;
    }
    d->dref_a = a;
    d->dref_b = b;
    return 0;
}

void dem_particle_set_motion(dem_t *d, size_t id, const double vel[3], const double spin[3])
{
    if (id >= d->n)
        return;
    size_t i = d->slot[id];
    if (i >= d->nfree)
        return;
    d->vx[i] = vel ? vel[0] : 0.0;
    d->vy[i] = vel ? vel[1] : 0.0;
    d->vz[i] = vel ? vel[2] : 0.0;
    d->wx[i] = spin ? spin[0] : 0.0;
    d->wy[i] = spin ? spin[1] : 0.0;
    d->wz[i] = spin ? spin[2] : 0.0;
}

/* Whether the bonds go through the contact bonds' blocks, on the threads;
 * parallel bonds have a serial pass of their own. */
static bool bonds_in_blocks(const dem_t *d)
{
    return d->cfg.bond_model != DEM_BOND_PARALLEL && d->blocks != NULL && d->bonds.n > 0;
}

/* Everything, on one thread. */
static dem_share_t share_all(const dem_t *d)
{
    return (dem_share_t){ 0U, (uint32_t)d->nfree, ~0U };
}

/* The contact list of one split between nt threads: thread t's part of the
 * broken bonds and of the neighbour pairs. */
static void contacts_share(dem_t *d, int t, int nt)
{
    dem_pairs_t *lists[2] = { &d->broken, &d->nbr };
    size_t touching = 0;
    for (int l = 0; l < 2; l++) {
        const size_t n = lists[l]->n;
        touching += dem_force_contacts(d, lists[l], n * (size_t)t / (size_t)nt,
                                       n * (size_t)(t + 1) / (size_t)nt);
    }
    d->tslot[t].touching = touching;
}

/* Forces at the present positions, phase 1 of thread t of nt: its bond
 * blocks (the free spheres' sums were cleared by the kick that used them, or
 * at creation; each slab clears the group members it owns) and its part of
 * the contacts. With energy, the bonds' strain energy is summed on the way. */
static void forces_apart(dem_t *d, int t, int nt, bool energy)
{
    if (bonds_in_blocks(d)) {
        dem_force_bonds_contact(d, t, nt, energy);
    } else if (t == 0) { /* the parallel bonds, on the first thread */
        dem_force_clear_members(d, ~0U);
        d->strain_bonds2 = 0.0;
        if (d->cfg.bond_model == DEM_BOND_PARALLEL)
            dem_force_bonds_parallel(d, energy ? &d->strain_bonds2 : NULL);
    }
    contacts_share(d, t, nt);
}

/* Phase 2, once every thread's phase 1 is done: each sphere of own gets the
 * spills owed to it in block order, then the contacts in list order (broken
 * bonds first); the groups of own sum their reactions, in member order (and,
 * in a step, add them to the sums since the last dem_group_force_reset). */
static void forces_owed(dem_t *d, int t, int nt, const dem_share_t *own, bool step)
{
    if (bonds_in_blocks(d))
        dem_force_bonds_gather(d, t, nt, own);
    dem_force_contacts_add(d, &d->broken, own);
    dem_force_contacts_add(d, &d->nbr, own);
    double gf[DEM_MAX_GROUPS][3] = { { 0.0 } };
    for (size_t q = 0; q < d->nkin_live; q++) {
        const size_t i = d->kin_live[q];
        const int g = d->group[i];
        if (!(own->groups >> g & 1U))
            continue;
        const double *fr = dem_force_rec(d, i);
        gf[g][0] += fr[DEM_F];
        gf[g][1] += fr[DEM_F + 1];
        gf[g][2] += fr[DEM_F + 2];
    }
    for (int g = 0; g < DEM_MAX_GROUPS; g++) {
        if (!(own->groups >> g & 1U))
            continue;
        for (int k = 0; k < 3; k++) {
            d->grp[g].gf[k] = gf[g][k];
            if (step)
                d->grp[g].gf_sum[k] += gf[g][k];
        }
    }
}

/* Phase 3, on one thread after phase 1: the breaks in block order, the
 * count of contacts, with energy the strain energy at these positions
 * (strain_next_j: the step that wants it is spared a pass of its own over
 * every pair). */
static void forces_tally(dem_t *d, int nt, bool energy)
{
    double e2 = d->strain_bonds2;
    if (bonds_in_blocks(d))
        e2 = 0.0 + dem_force_bonds_finish(d, nt, energy);
    d->contacts = 0;
    for (int t = 0; t < nt; t++)
        d->contacts += d->tslot[t].touching;
    if (energy) {
        e2 = dem_force_contacts_strain(&d->broken, e2);
        e2 = dem_force_contacts_strain(&d->nbr, e2);
        d->strain_next_j = 0.5 * e2;
    }
}

/* Forces at the present positions, from zero, on one thread (a new model). */
static void compute_forces(dem_t *d, bool energy)
{
    const dem_share_t all = share_all(d);
    forces_apart(d, 0, 1, energy);
    forces_owed(d, 0, 1, &all, false);
    forces_tally(d, 1, energy);
    if (d->nbrk > 0)
        dem_bonds_retire(d); /* d->nbrk back to 0 */
}

/* One step is kick (with the forces at x(n)), drift to x(n+1), forces at x(n+1):
 * the leapfrog form of velocity Verlet. Between steps positions and forces agree,
 * and velocities are those of the last drift.
 *
 * All the steps of a call run in one parallel region: each thread kicks the
 * spheres its slabs own, and after a barrier (every position new) runs its
 * blocks and its part of the contacts; after a second barrier each thread
 * adds what its own spheres are owed, which are all that its next kick
 * reads. Only a step with a break (the bonds move between lists) or a
 * neighbour-list rebuild has more, one thread working between two barriers.
 * Each sphere gets its sums in an order fixed by the model, so any thread
 * count gives the same bits. */
void dem_step(dem_t *d, long nsteps, bool energy)
{
    const double t0 = d->adapt.on ? dem_wall_s() : 0.0;
    if (energy && nsteps == 1) /* at x(n): no force pass before it to sum it */
        d->energy.strain_j = dem_force_strain_energy(d);
#pragma omp parallel num_threads(d->threads) if (d->threads > 1)
    {
#ifdef _OPENMP
        const int t = omp_get_thread_num(), nt = omp_get_num_threads();
#else
        const int t = 0, nt = 1;
#endif
        double travel_m = d->travel_m; /* each thread's copy: the same sums */
        for (long s = 0; s < nsteps; s++) {
            const bool e = energy && s == nsteps - 1;
            if (t == 0 && e && nsteps > 1) /* at x(n): found by the last step's force pass */
                d->energy.strain_j = d->strain_next_j;
            const dem_share_t own = nt > 1 ? dem_force_thread_share(d, t, nt) : share_all(d);
            d->tslot[t].vmax2 = dem_integrate(d, &own, e);
#pragma omp barrier
            double vmax2 = 0.0;
            for (int u = 0; u < nt; u++)
                vmax2 = d->tslot[u].vmax2 > vmax2 ? d->tslot[u].vmax2 : vmax2;
            travel_m += sqrt(vmax2) * d->dt;
            if (t == 0) {
                dem_integrate_finish(d, e);
                d->time += d->dt;
                d->steps++;
                d->travel_m = travel_m;
            }
            /* Rebuild once some particle may have used half the skin. A failed
             * rebuild (out of memory) keeps the old list and tries again next step. */
            if (2.0 * travel_m > d->skin_m) {
                if (t == 0)
                    (void)dem_neigh_build(d);
#pragma omp barrier
                travel_m = d->travel_m;
            }
            const bool e_next = energy && s == nsteps - 2;
            forces_apart(d, t, nt, e_next);
#pragma omp barrier
            forces_owed(d, t, nt, &own, true);
            if (t == 0)
                forces_tally(d, nt, e_next);
            /* The breaks: in the blocks' lists, or in d->nbrk (parallel bonds),
             * both written before the last barrier and left alone until the
             * next. */
            if (bonds_in_blocks(d) ? dem_force_bonds_broke(d, nt) : d->nbrk > 0) {
#pragma omp barrier
                if (t == 0)
                    dem_bonds_retire(d); /* d->nbrk back to 0 */
#pragma omp barrier
            }
        }
    }
    d->gf_steps += (uint64_t)nsteps;
    if (d->adapt.on)
        dem_threads_adapt(d, nsteps, dem_wall_s() - t0);
}

int dem_set_simd(dem_t *d, dem_simd_t path, char *err, size_t err_len)
{
    if (!dem_simd_supported(path)) {
        snprintf(err, err_len, "the %s path cannot run on this processor or build",
                 dem_simd_name(path));
        return -1;
    }
    d->path = path;
    dem_force_records(d, 0, d->nfree); /* a vector path reads them from the next step on */
    return 0;
}

dem_simd_t dem_simd(const dem_t *d)
{
    return d->path;
}

int dem_threads(const dem_t *d)
{
    return d->threads_max;
}

bool dem_threads_automatic(const dem_t *d)
{
    return d->adapt.on;
}

double dem_threads_share(const dem_t *d)
{
    const uint64_t all = d->adapt.steps_on[0] + d->adapt.steps_on[1];
    return d->adapt.on ? (all ? (double)d->adapt.steps_on[1] / (double)all : 1.0)
                       : (d->threads_max > 1 ? 1.0 : 0.0);
}

int dem_threads_available(void)
{
#ifdef _OPENMP
    const int n = omp_get_num_procs(); /* the cores this process may run on */
    return n < 1 ? 1 : n > DEM_MAX_THREADS ? DEM_MAX_THREADS : n;
#else
    return 1;
#endif
}

double dem_group_response(dem_t *d, int g, int axis, double delta_m, long n)
{
    if (g < 0 || g >= DEM_MAX_GROUPS || axis < 0 || axis > 2 || n < 1 || !(delta_m != 0.0))
        return NAN;
    /* Everything a few steps change, saved: particle state, the spring
     * histories of every list, the groups, the clock. */
    const size_t np = d->n, no = d->broken.n;
    double *const parr[] = { d->x, d->y, d->z, d->vx, d->vy, d->vz, d->wx, d->wy, d->wz };
    const size_t npa = sizeof parr / sizeof parr[0], nf = DEM_F_STRIDE * np;
    dem_pairs_t *const lists[3] = { &d->bonds, &d->broken, &d->nbr };
    size_t nstate = 0;
    for (int l = 0; l < 3; l++)
        nstate += dem_pairs_state_len(lists[l]);
    double *save = malloc((npa * np + nf + nstate + 1) * sizeof *save);
    if (save == NULL)
        return NAN;
    double *w = save;
    for (size_t a = 0; a < npa; a++, w += np)
        memcpy(w, parr[a], np * sizeof *w);
    memcpy(w, d->f, nf * sizeof *w);
    w += nf;
    for (int l = 0; l < 3; l++)
        w = dem_pairs_state_save(lists[l], w);
    double gv[DEM_MAX_GROUPS][3], gw[DEM_MAX_GROUPS][3];
    double gvl[DEM_MAX_GROUPS][3], gwl[DEM_MAX_GROUPS][3];
    dem_group_state_t grp[DEM_MAX_GROUPS];
    memcpy(gv, d->gv, sizeof gv);
    memcpy(gw, d->gw, sizeof gw);
    memcpy(gvl, d->gv_last, sizeof gvl);
    memcpy(gwl, d->gw_last, sizeof gwl);
    memcpy(grp, d->grp, sizeof grp);
    const uint64_t gf_steps = d->gf_steps, steps = d->steps, rebuilds = d->rebuilds;
    const double time = d->time, travel = d->travel_m;
    const dem_energy_t energy = d->energy;
    const size_t contacts = d->contacts;
    /* The probe: the group moves delta along the axis over n steps. */
    double v[3] = { gv[g][0], gv[g][1], gv[g][2] };
    v[axis] += delta_m / ((double)n * d->dt);
    memcpy(d->gv[g], v, sizeof v);
    dem_group_force_reset(d);
    dem_step(d, n, false);
    double f[3];
    dem_group_force_mean(d, g, f);
    const int clean = d->broken.n == no && d->rebuilds == rebuilds;
    double k = clean ? -(f[axis] - grp[g].gf[axis]) / delta_m : NAN;
    if (clean) {
        const double *r = save;
        for (size_t a = 0; a < npa; a++, r += np)
            memcpy(parr[a], r, np * sizeof *r);
        memcpy(d->f, r, nf * sizeof *r);
        r += nf;
        for (int l = 0; l < 3; l++)
            r = dem_pairs_state_load(lists[l], r);
        memcpy(d->gv, gv, sizeof gv);
        memcpy(d->gw, gw, sizeof gw);
        memcpy(d->gv_last, gvl, sizeof gvl);
        memcpy(d->gw_last, gwl, sizeof gwl);
        memcpy(d->grp, grp, sizeof grp);
        d->gf_steps = gf_steps;
        d->steps = steps;
        d->time = time;
        d->travel_m = travel;
        d->energy = energy;
        d->contacts = contacts;
    }
    free(save);
    return k;
}

void dem_energy(const dem_t *d, dem_energy_t *e)
{
    *e = d->energy;
}

void dem_stats(const dem_t *d, dem_stats_t *s)
{
    *s = (dem_stats_t){
        .particles = d->n,
        .free = d->nfree,
        .kinematic = d->n - d->nfree,
        .bonds_made = d->bonds_made,
        .bonds_intact = d->bonds.n,
        .bonds_broken = d->broken.n,
        .broken_tension = d->broken_tension,
        .broken_shear = d->broken_shear,
        .contacts = d->contacts,
        .neighbour_pairs = d->nbr.n,
        .steps = d->steps,
        .rebuilds = d->rebuilds,
        .time_s = d->time,
        .dt_s = d->dt,
        .critical_dt_s = dem_critical_dt(d),
        .mass_scale = d->cfg.mass_scale,
        .coordination = d->n ? 2.0 * (double)d->bonds_made / (double)d->n : 0.0,
    };
    /* Rattlers: free particles that were never bonded to anything. */
    size_t never = 0;
    uint8_t *m = d->mark;
    memset(m, 0, d->n);
    const dem_pairs_t *l[2] = { &d->bonds, &d->broken };
    for (int a = 0; a < 2; a++)
        for (size_t k = 0; k < l[a]->n; k++)
            m[l[a]->i[k]] = m[l[a]->j[k]] = 1;
    for (size_t i = 0; i < d->nfree; i++)
        never += m[i] == 0;
    s->rattlers = never;
}

void dem_particle(const dem_t *d, size_t id, dem_particle_t *p)
{
    *p = (dem_particle_t){ 0 };
    if (id >= d->n)
        return;
    size_t i = d->slot[id];
    int g = d->group[i];
    if (i >= d->nfree) {
        /* Members that are not live wait for the next rebuild: place them now. */
        p->pos[0] = d->x0[i - d->nfree] + d->grp[g].gu[0];
        p->pos[1] = d->y0[i - d->nfree] + d->grp[g].gu[1];
        p->pos[2] = d->z0[i - d->nfree] + d->grp[g].gu[2];
    } else {
        p->pos[0] = d->x[i];
        p->pos[1] = d->y[i];
        p->pos[2] = d->z[i];
    }
    const double v[3] = { d->vx[i], d->vy[i], d->vz[i] }, w[3] = { d->wx[i], d->wy[i], d->wz[i] };
    const double *fr = dem_force_rec(d, i);
    for (int k = 0; k < 3; k++) {
        p->vel[k] = v[k];
        p->spin[k] = w[k];
        p->force[k] = fr[DEM_F + k];
        p->torque[k] = fr[DEM_T + k];
    }
    p->radius = d->r[i];
    p->mass_kg = d->mass_real[i];
    p->group = g;
    p->bonds = d->nbond[i];
}

/* A bond's present forces, from the stored state and the positions. */
void dem_bond(const dem_t *d, size_t k, dem_bond_info_t *b)
{
    *b = (dem_bond_info_t){ .broke_at_s = -1.0 };
    const dem_pairs_t *p;
    size_t q;
    if (k < d->bonds.n) {
        p = &d->bonds;
        q = k;
        b->intact = true;
    } else if (k - d->bonds.n < d->broken.n) {
        p = &d->broken;
        q = k - d->bonds.n;
        b->mode = p->mode[q];
        b->broke_at_s = p->t_break[q];
    } else {
        return;
    }
    uint32_t i = p->i[q], j = p->j[q];
    b->i = d->orig[i];
    b->j = d->orig[j];
    dem_particle_t a, c;
    dem_particle(d, b->i, &a);
    dem_particle(d, b->j, &c);
    double e[3], dist = 0.0;
    for (int m = 0; m < 3; m++) {
        e[m] = c.pos[m] - a.pos[m];
        dist += e[m] * e[m];
        b->mid[m] = 0.5 * (c.pos[m] + a.pos[m]);
    }
    dist = sqrt(dist);
    const dem_config_t *cfg = &d->cfg;
    double fn = 0.0;
    if (b->intact && cfg->bond_model == DEM_BOND_PARALLEL) {
        double R = p->pr[q], A = PI * R * R;
        fn = cfg->pb_kn_pa_per_m * A * (dist - p->rest[q]);
        if (dist < p->rest[q])
            fn += cfg->kn_n_per_m * (dist - p->rest[q]);
        b->shear[0] = p->pfx[q] + p->fsx[q];
        b->shear[1] = p->pfy[q] + p->fsy[q];
        b->shear[2] = p->pfz[q] + p->fsz[q];
        for (int m = 0; m < 3; m++)
            b->moment[m] = (m == 0 ? p->mbx[q] : m == 1 ? p->mby[q] : p->mbz[q]) + p->mt[q] * e[m] / dist;
    } else {
        fn = cfg->kn_n_per_m * (dist - p->rest[q]);
        if (!b->intact && fn > 0.0)
            fn = 0.0;
        b->shear[0] = p->fsx[q];
        b->shear[1] = p->fsy[q];
        b->shear[2] = p->fsz[q];
    }
    b->normal_n = fn;
}

size_t dem_intact_bonds(const dem_t *d)
{
    return d->bonds.n;
}

size_t dem_broken_bonds(const dem_t *d)
{
    return d->broken.n;
}

double dem_time(const dem_t *d)
{
    return d->time;
}

int dem_particle_group(const dem_t *d, size_t id)
{
    return id < d->n ? d->group[d->slot[id]] : DEM_FREE;
}

/* Bond k's list and place in it; NULL past the last. */
static const dem_pairs_t *bond_at(const dem_t *d, size_t k, size_t *q)
{
    if (k < d->bonds.n) {
        *q = k;
        return &d->bonds;
    }
    if (k - d->bonds.n < d->broken.n) {
        *q = k - d->bonds.n;
        return &d->broken;
    }
    return NULL;
}

void dem_bond_ends(const dem_t *d, size_t k, uint32_t *i, uint32_t *j)
{
    size_t q;
    const dem_pairs_t *p = bond_at(d, k, &q);
    if (p == NULL)
        return;
    *i = d->orig[p->i[q]];
    *j = d->orig[p->j[q]];
}

/* The centres as the last force pass saw them: a bond's ends are free or group
 * members in touch, which every step moves. */
void dem_bond_geometry(const dem_t *d, size_t k, dem_bond_geom_t *g)
{
    size_t q;
    const dem_pairs_t *p = bond_at(d, k, &q);
    if (p == NULL)
        return;
    const uint32_t i = p->i[q], j = p->j[q];
    g->i = d->orig[i];
    g->j = d->orig[j];
    g->e[0] = d->x[j] - d->x[i];
    g->e[1] = d->y[j] - d->y[i];
    g->e[2] = d->z[j] - d->z[i];
    g->mid[0] = 0.5 * (d->x[i] + d->x[j]);
    g->mid[1] = 0.5 * (d->y[i] + d->y[j]);
    g->mid[2] = 0.5 * (d->z[i] + d->z[j]);
    g->rest_m = p->rest[q];
    g->radius_m = p->kind == DEM_PAIRS_PBOND ? p->pr[q] : 0.0;
}

void dem_force_balance(const dem_t *d, double f[3], double m[3])
{
    double sf[3] = { 0.0, 0.0, 0.0 }, sm[3] = { 0.0, 0.0, 0.0 };
    for (size_t i = 0; i < d->n; i++) {
        /* Forces and positions agree between steps; members that are not live
         * carry no force (and may not have been moved yet). */
        const double p[3] = { d->x[i], d->y[i], d->z[i] };
        const double *fr = dem_force_rec(d, i), *F = fr + DEM_F, *T = fr + DEM_T;
        sf[0] += F[0];
        sf[1] += F[1];
        sf[2] += F[2];
        sm[0] += p[1] * F[2] - p[2] * F[1] + T[0];
        sm[1] += p[2] * F[0] - p[0] * F[2] + T[1];
        sm[2] += p[0] * F[1] - p[1] * F[0] + T[2];
    }
    for (int k = 0; k < 3; k++) {
        f[k] = sf[k];
        m[k] = sm[k];
    }
}

/* dem_specimen.c - the bonded-particle dumb-bell in the grips (see dem_specimen.h). */
#include "dem_specimen.h"
#include <math.h>           /* ceil, sqrt, fabs, isfinite */
#include <stdio.h>          /* snprintf */
#include <stdlib.h>         /* calloc, malloc, realloc, free */
#include <string.h>         /* strcmp */

#define SLOPE_WINDOW 64     /* intervals in the stiffness fit */

struct dem_specimen {
    dumbbell_t g;
    dem_specimen_config_t cfg;
    dem_t *d;
    dem_specimen_stats_t st;
    /* stiffness: ring of (elongation, force) */
    double ring_u[SLOPE_WINDOW], ring_f[SLOPE_WINDOW];
    unsigned ring_n, ring_at;
    double stiffness;
    size_t broken_seen;       /* broken-bond count at the last connectivity check */
    dem_specimen_sample_t *hist;
    size_t nhist, hist_cap;
    size_t peak_at;           /* history index of the peak */
    uint32_t *uf;             /* union-find parents, one per particle id */
    size_t n;                 /* particles */
    uint32_t grip0;           /* a particle of the fixed grip (group 0), as grips_joined found it */
};

int dem_specimen_preset(const char *name, dem_specimen_config_t *c, char *err, size_t err_len)
{
    /* Common to all: the paper's 0.43-0.5 mm spheres of 753 kg/m3 (Table 2),
     * about 2 200 of them at porosity 0.51 (the densest two layers in the 2 mm
     * thickness take, see dem_pack.h), bonded to every neighbour within 1.5
     * diameters, bond strengths scattered by 20 % (Table 2 gives ranges, and a
     * uniform strength leaves no small load drops before the peak), friction 1,
     * local damping 0.7, 5 steps per millisecond. */
    dem_specimen_config_t p = {
        .pack = dem_pack_config_default(),
        .model = dem_config_default(),
        .steps_per_ms = 5.0,
    };
    p.model.density_kg_per_m3 = 753.0;
    p.model.friction = 1.0;
    p.model.bond_gap = 1.0;
    p.model.strength_cov = 0.2;
    if (name == NULL || name[0] == '\0' || strcmp(name, "default") == 0 ||
        strcmp(name, "fresh") == 0 || strcmp(name, "dry") == 0) {
        /* Calibrated to the paper's measured averages through the whole machine
         * (docs/series.md, "Calibration"): `tensile calibrate --material fresh`
         * and `--material dry` found kn (ks in its ratio 0.657) and the bond
         * strengths for which the firmware's modulus and tensile strength,
         * means of seeds 1-8, are the fresh pith's 60 MPa and 1.09 MPa (the
         * default) and the dry pith's 120 MPa and 0.86 MPa; four digits kept.
         * The material itself is about 1.23 times less stiff than the machine
         * reads: the dumb-bell's wide ends stretch less than its neck. */
        int dry = name != NULL && strcmp(name, "dry") == 0;
        p.model.kn_n_per_m = dry ? 5.696e4 : 2.837e4;
        p.model.ks_n_per_m = dry ? 3.743e4 : 1.864e4;
        p.model.nbond_n = dry ? 0.7640 : 0.9654;
        p.model.sbond_n = dry ? 0.7640 : 0.9654;
        /* The parallel-bond option, per area of a mean sphere's disc (6.8e-7 m2):
         * the same stiffness and strength, rounded (not calibrated on its own). */
        p.model.pb_kn_pa_per_m = dry ? 1.0e11 : 5.0e10;
        p.model.pb_ks_pa_per_m = dry ? 6.8e10 : 3.3e10;
        p.model.pb_sigma_pa = dry ? 1.1e6 : 1.4e6;
        p.model.pb_tau_pa = dry ? 1.1e6 : 1.4e6;
    } else if (strcmp(name, "model1") == 0 || strcmp(name, "model2") == 0) {
        /* Table 3: kn, ks, n-bond and s-bond (as contact-bond forces, N). Its
         * porosity 0.65 is no sphere packing with a load path (random loose
         * packing is about 0.45, and these two layers jam near 0.5): it stands
         * for the pith's bulk density (753 x 0.35 = 264 kg/m3). Its radius 0.5 mm
         * is Table 2's upper bound: the range is used, as mono-sized spheres in
         * two layers pack poorly (docs/dem.md). */
        int two = strcmp(name, "model2") == 0;
        p.model.kn_n_per_m = two ? 2.0e6 : 1.5e6;
        p.model.ks_n_per_m = 1.0e6;
        p.model.nbond_n = two ? 50.0 : 10.0;
        p.model.sbond_n = two ? 50.0 : 10.0;
        p.model.pb_kn_pa_per_m = two ? 2.9e12 : 2.2e12;
        p.model.pb_ks_pa_per_m = 1.5e12;
        p.model.pb_sigma_pa = two ? 74e6 : 14.7e6;
        p.model.pb_tau_pa = two ? 74e6 : 14.7e6;
    } else {
        snprintf(err, err_len,
                 "unknown DEM preset '%s' (known: default, fresh, dry, model1, model2)", name);
        return -1;
    }
    *c = p;
    return 0;
}

int dem_specimen_check(const dumbbell_t *g, const dem_specimen_config_t *c, char *err,
                       size_t err_len)
{
    if (dumbbell_check(g, err, err_len) != 0)
        return -1;
    dem_config_t m = c->model;
    if (c->steps_per_ms > 0.0)
        m.mass_scale = 1.0; /* chosen later */
    if (dem_config_check(&m, err, err_len) != 0)
        return -1;
    if (!(c->steps_per_ms >= 0.0) || c->steps_per_ms > 1e6) {
        snprintf(err, err_len, "DEM steps per ms must be in [0, 1e6] (got %g)", c->steps_per_ms);
        return -1;
    }
    if (!(g->grip_distance_m > 4.0 * c->pack.radius_max_m)) {
        snprintf(err, err_len, "grip distance %g mm leaves no room between the grips for %g mm spheres",
                 g->grip_distance_m * 1e3, c->pack.radius_max_m * 1e3);
        return -1;
    }
    return 0;
}

static uint32_t uf_find(uint32_t *p, uint32_t a)
{
    while (p[a] != a) {
        p[a] = p[p[a]]; /* path halving */
        a = p[a];
    }
    return a;
}

/* Are the grips still joined by intact bonds? If not, where did they part? */
static bool grips_joined(dem_specimen_t *s)
{
    const dem_t *d = s->d;
    uint32_t *p = s->uf;
    for (size_t i = 0; i < s->n; i++)
        p[i] = (uint32_t)i;
    /* Each grip is one body: join its members first. */
    uint32_t first[2] = { 0, 0 };
    bool seen[2] = { false, false };
    for (size_t i = 0; i < s->n; i++) {
        const int g = dem_particle_group(d, i);
        if (g != 0 && g != 1)
            continue;
        if (!seen[g]) {
            seen[g] = true;
            first[g] = (uint32_t)i;
        } else {
            p[uf_find(p, (uint32_t)i)] = uf_find(p, first[g]);
        }
    }
    const size_t intact = dem_intact_bonds(d);
    for (size_t k = 0; k < intact; k++) {
        uint32_t i, j;
        dem_bond_ends(d, k, &i, &j);
        uint32_t a = uf_find(p, i), b = uf_find(p, j);
        if (a != b)
            p[a] = b;
    }
    s->grip0 = first[0];
    if (!seen[0] || !seen[1])
        return true; /* a grip with nobody in it cannot part */
    return uf_find(p, first[0]) == uf_find(p, first[1]);
}

/* How far a broken bond's ends are now beyond its length when it was made. */
static double opening_m(const dem_bond_geom_t *b)
{
    return sqrt(b->e[0] * b->e[0] + b->e[1] * b->e[1] + b->e[2] * b->e[2]) - b->rest_m;
}

/* The crack: broken bonds [from, now) in the order they broke, or, once the
 * grips have parted (uf holds the clusters), those whose two ends lie on
 * different sides; their mean x and spread along x. Where the force fell with
 * the grips still joined (a ligament left) and no bond broke after the peak (the
 * crack ran within the peak's tick), it is the broken bonds that have opened:
 * more than a quarter of the widest opening (the damage elsewhere opens by
 * microns, the crack by the released stretch of the fragments). */
static void locate_fracture(dem_specimen_t *s, size_t from, bool parted)
{
    const dem_t *d = s->d;
    uint32_t *p = s->uf, left = parted ? uf_find(p, s->grip0) : 0;
    const size_t intact = dem_intact_bonds(d), broken = dem_broken_bonds(d);
    dem_bond_geom_t b;
    double widest_m = 0.0;
    if (!parted && from >= broken) {
        for (size_t k = 0; k < broken; k++) {
            dem_bond_geometry(d, intact + k, &b);
            const double o = opening_m(&b);
            widest_m = o > widest_m ? o : widest_m;
        }
        from = 0;
    }
    double sum = 0.0, sum2 = 0.0;
    size_t n = 0;
    for (size_t k = parted ? 0 : from; k < broken; k++) {
        dem_bond_geometry(d, intact + k, &b);
        if (parted && (uf_find(p, b.i) == left) == (uf_find(p, b.j) == left))
            continue;
        if (widest_m > 0.0 && opening_m(&b) < 0.25 * widest_m)
            continue;
        double x = b.mid[0];
        sum += x;
        sum2 += x * x;
        n++;
    }
    s->st.fracture_bonds = n;
    if (n > 0) {
        double mean = sum / (double)n, var = sum2 / (double)n - mean * mean;
        s->st.fracture_x_m = mean;
        s->st.fracture_spread_m = var > 0.0 ? sqrt(var) : 0.0;
    }
}

/* Uniaxial-strain modulus of the bonds in the neck if every sphere followed the
 * mean strain (Voigt): (1/V) sum d^2 (kn nx^4 + ks nx^2 (1 - nx^2)). An upper
 * bound (the spheres do relax), good enough to start the plant's solver. */
static double affine_neck_modulus(const dem_specimen_t *s)
{
    const dem_t *d = s->d;
    const dem_config_t *c = &s->cfg.model;
    const double half = 0.5 * s->g.neck_length_m;
    double sum = 0.0;
    const size_t intact = dem_intact_bonds(d);
    for (size_t k = 0; k < intact; k++) {
        dem_bond_geom_t b;
        dem_bond_geometry(d, k, &b);
        double mx = b.mid[0];
        if (fabs(mx) > half)
            continue;
        double ex = b.e[0], ey = b.e[1], ez = b.e[2];
        double d2 = ex * ex + ey * ey + ez * ez, nx2 = ex * ex / d2;
        double kn = c->kn_n_per_m, ks = c->ks_n_per_m;
        if (c->bond_model == DEM_BOND_PARALLEL) {
            double r = b.radius_m;
            kn = c->pb_kn_pa_per_m * 3.14159265358979323846 * r * r;
            ks = c->pb_ks_pa_per_m * 3.14159265358979323846 * r * r;
        }
        sum += d2 * (kn * nx2 * nx2 + ks * nx2 * (1.0 - nx2));
    }
    double v = s->g.neck_length_m * s->g.neck_width_m * s->g.thickness_m;
    return sum / v;
}

/* Whole steps in an interval, none longer than the stable one. */
static long steps_in(const dem_specimen_t *s, double dt_s)
{
    double nominal = s->cfg.steps_per_ms > 0.0 ? 1e-3 / s->cfg.steps_per_ms
                                               : s->cfg.model.dt_safety * dem_critical_dt(s->d);
    if (s->cfg.model.dt_s > 0.0)
        nominal = s->cfg.model.dt_s;
    long n = (long)ceil(dt_s / nominal * (1.0 - 1e-12));
    return n < 1 ? 1 : n;
}

/* Share of the grips' compliance (the integral of dx / w(x)) from the fixed grip
 * line to x, for each x: 0 at the fixed grip, 1 at the moving one. Trapezoids on
 * a fine table, interpolated. */
static void compliance_share(const dumbbell_t *g, const double *x, size_t n, double *share)
{
    enum { STEPS = 2000 };
    static double cum[STEPS + 1]; /* one table at a time: creation is not concurrent */
    const double a = -0.5 * g->grip_distance_m, h = g->grip_distance_m / STEPS;
    cum[0] = 0.0;
    for (int k = 1; k <= STEPS; k++)
        cum[k] = cum[k - 1] + 0.5 * h * (1.0 / dumbbell_width_at(g, a + (k - 1) * h) +
                                         1.0 / dumbbell_width_at(g, a + k * h));
    for (size_t i = 0; i < n; i++) {
        double f = (x[i] - a) / h;
        if (f <= 0.0) {
            share[i] = 0.0;
        } else if (f >= STEPS) {
            share[i] = 1.0;
        } else {
            int k = (int)f;
            share[i] = (cum[k] + (f - k) * (cum[k + 1] - cum[k])) / cum[STEPS];
        }
    }
}

dem_specimen_t *dem_specimen_create(const dumbbell_t *g, const dem_specimen_config_t *c,
                                    char *err, size_t err_len)
{
    if (dem_specimen_check(g, c, err, err_len) != 0)
        return NULL;
    dem_packing_t pk;
    if (dem_pack_dumbbell(g, &c->pack, &pk, err, err_len) != 0)
        return NULL;
    dem_specimen_t *s = calloc(1, sizeof *s);
    int8_t *grp = malloc(pk.n ? pk.n : 1);
    if (s == NULL || grp == NULL) {
        snprintf(err, err_len, "out of memory for the specimen");
        free(s);
        free(grp);
        dem_packing_free(&pk);
        return NULL;
    }
    s->g = *g;
    s->cfg = *c;
    const double gl = 0.5 * g->grip_distance_m;
    for (size_t i = 0; i < pk.n; i++)
        grp[i] = pk.x[i] < -gl ? 0 : (pk.x[i] > gl ? 1 : DEM_FREE);
    dem_config_t m = c->model;
    if (c->steps_per_ms > 0.0)
        m.mass_scale = 1.0;
    const dem_input_t in = { pk.n, pk.x, pk.y, pk.z, pk.r, grp };
    s->d = dem_create(&m, &in, c->pack.seed, err, err_len);
    free(grp);
    if (s->d == NULL) {
        dem_packing_free(&pk);
        free(s);
        return NULL;
    }
    s->n = pk.n;
    /* Quasi-statically a section at x moves with the grip times the share of the
     * compliance between the fixed grip and x: the frame the damping works in. */
    double *w = malloc(pk.n * sizeof *w);
    if (w == NULL) {
        snprintf(err, err_len, "out of memory for the specimen");
        dem_packing_free(&pk);
        dem_specimen_destroy(s);
        return NULL;
    }
    compliance_share(g, pk.x, pk.n, w);
    int rc = dem_set_damping_reference(s->d, 0, 1, w, err, err_len);
    free(w);
    dem_packing_free(&pk);
    if (rc != 0) {
        dem_specimen_destroy(s);
        return NULL;
    }
    if (c->steps_per_ms > 0.0) {
        /* S such that safety * sqrt(S) * dt_crit(1) = 1 ms / steps (never lighter
         * than real). */
        double want = 1e-3 / c->steps_per_ms;
        double dt1 = m.dt_safety * dem_critical_dt(s->d);
        double scale = want > dt1 ? (want / dt1) * (want / dt1) : 1.0;
        if (dem_set_mass_scale(s->d, scale, err, err_len) != 0) {
            dem_specimen_destroy(s);
            return NULL;
        }
    }
    s->uf = malloc((s->n ? s->n : 1) * sizeof *s->uf);
    if (s->uf == NULL) {
        snprintf(err, err_len, "out of memory for the specimen");
        dem_specimen_destroy(s);
        return NULL;
    }
    double e = affine_neck_modulus(s);
    s->st.initial_stiffness_n_per_m = e > 0.0 ? 1.0 / dumbbell_compliance(g, e) : 0.0;
    s->stiffness = s->st.initial_stiffness_n_per_m;
    /* The answer to a 1 ms move, as the plant will make them: a 1 nm probe
     * (linear, nothing breaks) that leaves the model as it was. */
    double k = dem_group_response(s->d, 1, 0, 1e-9, steps_in(s, 1e-3));
    s->st.tick_stiffness_n_per_m = isfinite(k) && k > 0.0 ? k : 0.0;
    s->st.fracture_time_s = -1.0;
    s->st.fracture_x_m = NAN;
    s->st.fracture_spread_m = NAN;
    return s;
}

void dem_specimen_destroy(dem_specimen_t *s)
{
    if (s == NULL)
        return;
    dem_destroy(s->d);
    free(s->uf);
    free(s->hist);
    free(s);
}

static void update_stiffness(dem_specimen_t *s, double u, double f)
{
    s->ring_u[s->ring_at] = u;
    s->ring_f[s->ring_at] = f;
    s->ring_at = (s->ring_at + 1) % SLOPE_WINDOW;
    if (s->ring_n < SLOPE_WINDOW)
        s->ring_n++;
    if (s->st.broken)
        return;
    if (s->ring_n < SLOPE_WINDOW / 4)
        return;
    double mu = 0.0, mf = 0.0;
    for (unsigned k = 0; k < s->ring_n; k++) {
        mu += s->ring_u[k];
        mf += s->ring_f[k];
    }
    mu /= s->ring_n;
    mf /= s->ring_n;
    double suu = 0.0, suf = 0.0, umin = INFINITY, umax = -INFINITY;
    for (unsigned k = 0; k < s->ring_n; k++) {
        double du = s->ring_u[k] - mu;
        suu += du * du;
        suf += du * (s->ring_f[k] - mf);
        umin = s->ring_u[k] < umin ? s->ring_u[k] : umin;
        umax = s->ring_u[k] > umax ? s->ring_u[k] : umax;
    }
    /* A fit over less than 0.2 um of travel is the noise's slope, not the
     * specimen's: keep the last estimate (the crosshead may be standing). */
    if (umax - umin < 0.2e-6 || !(suu > 0.0))
        return;
    double k = suf / suu;
    s->stiffness = k > 0.0 ? k : 0.0;
}

double dem_specimen_pull(dem_specimen_t *s, double elongation_m, double dt_s)
{
    dem_t *d = s->d;
    if (!(dt_s > 0.0) || !isfinite(elongation_m))
        return s->st.force_n;
    double h = dem_dt(d);
    long n = steps_in(s, dt_s);
    if (fabs(h - dt_s / (double)n) > 1e-15 * h) {
        char err[8];
        (void)dem_set_dt(d, dt_s / (double)n, err, sizeof err);
    }
    double u[3];
    dem_group_displacement(d, 1, u);
    const double v[3] = { (elongation_m - u[0]) / dt_s, 0.0, 0.0 };
    dem_group_set_motion(d, 1, v, NULL);
    dem_group_force_reset(d);
    dem_step(d, n, true);
    double f1[3], f0[3];
    dem_group_force_mean(d, 1, f1);
    dem_group_force_mean(d, 0, f0);
    dem_group_displacement(d, 1, u);
    /* The free spheres pull the moving grip back (-x) and the fixed one on (+x). */
    dem_specimen_stats_t *st = &s->st;
    st->elongation_m = u[0];
    st->force_n = -f1[0];
    st->force_fixed_n = f0[0];
    dem_energy_t e;
    dem_energy(d, &e);
    st->kinetic_j = e.kinetic_j;
    st->strain_j = e.strain_j;
    st->qs_ratio = e.strain_j > 0.0 ? e.kinetic_j / e.strain_j : 0.0;
    if (s->nhist == s->hist_cap) {
        size_t cap = s->hist_cap ? 2 * s->hist_cap : 4096;
        dem_specimen_sample_t *grown = realloc(s->hist, cap * sizeof *grown);
        if (grown != NULL) {
            s->hist = grown;
            s->hist_cap = cap;
        }
    }
    if (s->nhist < s->hist_cap)
        s->hist[s->nhist++] = (dem_specimen_sample_t){
            .time_s = dem_time(d), .elongation_m = st->elongation_m, .force_n = st->force_n,
            .force_fixed_n = st->force_fixed_n, .qs_ratio = st->qs_ratio,
            .bonds_broken = dem_broken_bonds(d),
        };
    if (st->force_n > st->peak_force_n && !st->broken) {
        st->peak_force_n = st->force_n;
        st->peak_elongation_m = st->elongation_m;
        st->bonds_broken_at_peak = dem_broken_bonds(d);
        st->qs_ratio_at_peak = st->qs_ratio;
        s->peak_at = s->nhist ? s->nhist - 1 : 0;
    }
    if (!st->parted && dem_broken_bonds(d) != s->broken_seen) {
        s->broken_seen = dem_broken_bonds(d);
        st->parted = !grips_joined(s);
        if (st->parted && st->broken)
            locate_fracture(s, 0, true); /* now the surface itself is known */
    }
    if (!st->broken && (st->parted || (st->peak_force_n > 0.0 &&
                                       st->elongation_m > st->peak_elongation_m &&
                                       st->force_n < 0.1 * st->peak_force_n))) {
        st->broken = true;
        st->fracture_time_s = dem_time(d);
        st->fracture_elongation_m = st->elongation_m;
        locate_fracture(s, st->bonds_broken_at_peak, st->parted);
    }
    update_stiffness(s, st->elongation_m, st->force_n);
    return st->force_n;
}

double dem_specimen_stiffness(const dem_specimen_t *s)
{
    double tangent = s->st.broken ? 0.0 : s->stiffness;
    return tangent > s->st.tick_stiffness_n_per_m ? tangent : s->st.tick_stiffness_n_per_m;
}

bool dem_specimen_broken(const dem_specimen_t *s)
{
    return s->st.broken;
}

void dem_specimen_stats(const dem_specimen_t *s, dem_specimen_stats_t *st)
{
    dem_stats_t m;
    dem_stats(s->d, &m);
    *st = s->st;
    st->tangent_stiffness_n_per_m = s->st.broken ? 0.0 : s->stiffness;
    /* The rise from half the peak to the peak: the loaded, quasi-static part
     * (the start, where the grip sets off, is a transient at no load). */
    double qmax = 0.0;
    for (size_t k = s->peak_at + 1; k-- > 0 && k < s->nhist;) {
        if (s->hist[k].force_n < 0.5 * st->peak_force_n)
            break;
        qmax = s->hist[k].qs_ratio > qmax ? s->hist[k].qs_ratio : qmax;
    }
    st->qs_ratio_max = qmax;
    st->particles = m.particles;
    st->free = m.free;
    st->gripped = m.kinematic;
    st->rattlers = m.rattlers;
    st->bonds_made = m.bonds_made;
    st->bonds_intact = m.bonds_intact;
    st->bonds_broken = m.bonds_broken;
    st->steps = m.steps;
    st->time_s = m.time_s;
    st->dt_s = m.dt_s;
    st->mass_scale = m.mass_scale;
}

const dem_specimen_sample_t *dem_specimen_history(const dem_specimen_t *s, size_t *n)
{
    *n = s->nhist;
    return s->hist;
}

const dem_specimen_config_t *dem_specimen_config(const dem_specimen_t *s)
{
    return &s->cfg;
}

const dem_t *dem_specimen_model(const dem_specimen_t *s)
{
    return s->d;
}

dem_t *dem_specimen_model_mut(dem_specimen_t *s)
{
    return s->d;
}

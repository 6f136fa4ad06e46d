/* specimen_dem.c - the DEM dumb-bell behind the plant's specimen interface (see specimen_dem.h). */
#include "specimen_dem.h"
#include <errno.h>                    /* errno */
#include <math.h>                     /* isfinite */
#include <stdio.h>                    /* snprintf, fprintf */
#include <stdlib.h>                   /* calloc, realloc, free */
#include <string.h>                   /* strerror, strlen */
#include <time.h>                     /* clock_gettime */
#include "dem_core/dem_vtk.h"         /* dem_vtk_write_particles, dem_vtk_write_bonds */
#include "host/common/outfile.h"      /* outfile_t: snapshots appear whole */

/* Each DEM key and the config field it sets: value in SI = key value * scale. */
typedef struct {
    hparam_id_t id;
    size_t offset; /* of a double in dem_specimen_config_t */
    double scale;
} key_map_t;

#define FIELD(f) offsetof(dem_specimen_config_t, f)
static const key_map_t keys[] = {
    { HPARAM_DEM_RADIUS_MIN_MM, FIELD(pack.radius_min_m), 1e-3 },
    { HPARAM_DEM_RADIUS_MAX_MM, FIELD(pack.radius_max_m), 1e-3 },
    { HPARAM_DEM_POROSITY, FIELD(pack.porosity), 1.0 },
    { HPARAM_DEM_DENSITY_KG_PER_M3, FIELD(model.density_kg_per_m3), 1.0 },
    { HPARAM_DEM_KN_N_PER_M, FIELD(model.kn_n_per_m), 1.0 },
    { HPARAM_DEM_KS_N_PER_M, FIELD(model.ks_n_per_m), 1.0 },
    { HPARAM_DEM_FRICTION, FIELD(model.friction), 1.0 },
    { HPARAM_DEM_BOND_GAP_RADII, FIELD(model.bond_gap), 1.0 },
    { HPARAM_DEM_NBOND_N, FIELD(model.nbond_n), 1.0 },
    { HPARAM_DEM_SBOND_N, FIELD(model.sbond_n), 1.0 },
    { HPARAM_DEM_STRENGTH_COV, FIELD(model.strength_cov), 1.0 },
    { HPARAM_DEM_PB_RADIUS_MULT, FIELD(model.pb_radius_mult), 1.0 },
    { HPARAM_DEM_PB_KN_PA_PER_M, FIELD(model.pb_kn_pa_per_m), 1.0 },
    { HPARAM_DEM_PB_KS_PA_PER_M, FIELD(model.pb_ks_pa_per_m), 1.0 },
    { HPARAM_DEM_PB_SIGMA_MPA, FIELD(model.pb_sigma_pa), 1e6 },
    { HPARAM_DEM_PB_TAU_MPA, FIELD(model.pb_tau_pa), 1e6 },
    { HPARAM_DEM_DAMPING, FIELD(model.damping), 1.0 },
    { HPARAM_DEM_DT_SAFETY, FIELD(model.dt_safety), 1.0 },
    { HPARAM_DEM_STEPS_PER_MS, FIELD(steps_per_ms), 1.0 },
    { HPARAM_DEM_MASS_SCALE, FIELD(model.mass_scale), 1.0 },
    { HPARAM_DEM_SKIN_RADII, FIELD(model.skin), 1.0 },
};
#undef FIELD
#define NKEYS (sizeof keys / sizeof keys[0])

static double *field(dem_specimen_config_t *c, size_t k)
{
    return (double *)((char *)c + keys[k].offset);
}

/* The preset's value of every DEM key (bond model included), in the keys' units. */
static int preset_values(const char *preset, double *v, char *err, size_t err_len)
{
    dem_specimen_config_t c;
    if (dem_specimen_preset(preset, &c, err, err_len) != 0)
        return -1;
    for (size_t k = 0; k < NKEYS; k++)
        v[keys[k].id] = *field(&c, k) / keys[k].scale;
    v[HPARAM_DEM_BOND_MODEL] = (double)c.model.bond_model;
    return 0;
}

int specimen_dem_preset_apply(const char *preset, hparams_t *p, const bool *user_set, char *err,
                              size_t err_len)
{
    double v[HPARAM_COUNT];
    if (preset_values(preset, v, err, err_len) != 0)
        return -1;
    for (size_t k = 0; k <= NKEYS; k++) {
        hparam_id_t id = k < NKEYS ? keys[k].id : HPARAM_DEM_BOND_MODEL;
        if (user_set == NULL || !user_set[id])
            p->v[id] = v[id];
    }
    return 0;
}

typedef struct {
    specimen_t base; /* first, so a specimen_t * is this struct's address */
    dem_specimen_t *core;
    double wall_s;
    /* snapshots */
    char dir[2048];
    double every_s, next_s;
    unsigned snapshots;
    double *times;
    bool was_broken;
    char output_error[160];
} dem_spec_t;

static const specimen_ops_t spec_ops;

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ParaView's file-series description: the snapshot files and their times. */
static int write_series(dem_spec_t *s, const char *what)
{
    char name[64];
    snprintf(name, sizeof name, "dem_%s.vtk.series", what);
    outfile_t f;
    if (outfile_open(&f, s->dir, name) != 0)
        return -1;
    fprintf(f.fp, "{\n  \"file-series-version\" : \"1.0\",\n  \"files\" : [\n");
    for (unsigned k = 0; k < s->snapshots; k++)
        fprintf(f.fp, "    { \"name\" : \"dem_%s_%06u.vtk\", \"time\" : %.9g }%s\n", what, k,
                s->times[k], k + 1 < s->snapshots ? "," : "");
    fprintf(f.fp, "  ]\n}\n");
    return outfile_commit(&f);
}

static void snapshot(dem_spec_t *s)
{
    const dem_t *d = dem_specimen_model(s->core);
    double *t = realloc(s->times, (s->snapshots + 1) * sizeof *t);
    if (t == NULL) {
        snprintf(s->output_error, sizeof s->output_error, "out of memory for the snapshot list");
        s->every_s = 0.0;
        return;
    }
    s->times = t;
    dem_specimen_stats_t st;
    dem_specimen_stats(s->core, &st);
    static const char *const what[2] = { "particles", "bonds" };
    for (int w = 0; w < 2; w++) {
        char name[64];
        snprintf(name, sizeof name, "dem_%s_%06u.vtk", what[w], s->snapshots);
        outfile_t f;
        int rc = outfile_open(&f, s->dir, name);
        if (rc == 0) {
            rc = w == 0 ? dem_vtk_write_particles(d, f.fp) : dem_vtk_write_bonds(d, f.fp);
            if (rc == 0)
                rc = outfile_commit(&f);
            else
                outfile_discard(&f);
        }
        if (rc != 0) {
            snprintf(s->output_error, sizeof s->output_error, "cannot write %.60s/%.30s: %.40s", s->dir,
                     name, strerror(errno));
            s->every_s = 0.0;
            return;
        }
    }
    s->times[s->snapshots++] = st.time_s;
    if (write_series(s, "particles") != 0 || write_series(s, "bonds") != 0) {
        snprintf(s->output_error, sizeof s->output_error, "cannot write the series files in %.60s: %.60s",
                 s->dir, strerror(errno));
        s->every_s = 0.0;
    }
}

static double spec_step(specimen_t *sp, double elongation_m, double dt_s)
{
    dem_spec_t *s = (dem_spec_t *)sp;
    double t0 = now_s();
    double f = dem_specimen_pull(s->core, elongation_m, dt_s);
    s->wall_s += now_s() - t0;
    if (s->every_s > 0.0) {
        dem_specimen_stats_t st;
        dem_specimen_stats(s->core, &st);
        bool fractured = st.broken && !s->was_broken;
        s->was_broken = st.broken;
        /* Half a tick of slack, so that every_s = 1 ms writes every tick. */
        if (fractured || st.time_s >= s->next_s - 0.5 * dt_s) {
            snapshot(s);
            while (s->next_s <= st.time_s + 0.5 * dt_s)
                s->next_s += s->every_s;
        }
    }
    return f;
}

static double spec_stiffness(const specimen_t *sp)
{
    return dem_specimen_stiffness(((const dem_spec_t *)sp)->core);
}

static bool spec_broken(const specimen_t *sp)
{
    return dem_specimen_broken(((const dem_spec_t *)sp)->core);
}

static void spec_destroy(specimen_t *sp)
{
    dem_spec_t *s = (dem_spec_t *)sp;
    dem_specimen_destroy(s->core);
    free(s->times);
    free(s);
}

static const specimen_ops_t spec_ops = {
    .name = "dem",
    .step = spec_step,
    .stiffness = spec_stiffness,
    .broken = spec_broken,
    .destroy = spec_destroy,
};

specimen_t *specimen_dem_create(const char *preset, const dumbbell_t *geometry,
                                const hparams_t *params, uint64_t seed, char *err, size_t err_len)
{
    double pv[HPARAM_COUNT];
    if (preset_values(preset, pv, err, err_len) != 0)
        return NULL;
    dem_specimen_config_t c;
    (void)dem_specimen_preset(preset, &c, err, err_len);
    /* The preset under the keys: a key left at its table default takes the preset's. */
    for (size_t k = 0; k <= NKEYS; k++) {
        hparam_id_t id = k < NKEYS ? keys[k].id : HPARAM_DEM_BOND_MODEL;
        const hparam_desc_t *h = &hparam_table[id];
        double v = params->v[id] == h->def ? pv[id] : params->v[id];
        if (!isfinite(v) || v < h->min || v > h->max) {
            snprintf(err, err_len, "%s: %g %s is outside %g..%g %s", h->key, v, h->unit, h->min,
                     h->max, h->unit);
            return NULL;
        }
        if (k < NKEYS)
            *field(&c, k) = v * keys[k].scale;
        else if (v != 0.0 && v != 1.0) {
            snprintf(err, err_len, "%s: %g is neither 0 (contact bonds) nor 1 (parallel bonds)",
                     h->key, v);
            return NULL;
        } else {
            c.model.bond_model = v == 1.0 ? DEM_BOND_PARALLEL : DEM_BOND_CONTACT;
        }
    }
    const double threads = params->v[HPARAM_DEM_THREADS];
    if (threads != (double)(int)threads) {
        snprintf(err, err_len, "dem_threads: %g is not a whole number of threads", threads);
        return NULL;
    }
    c.model.threads = (int)threads;
    c.pack.seed = seed;
    dem_spec_t *s = calloc(1, sizeof *s);
    if (s == NULL) {
        snprintf(err, err_len, "out of memory for the DEM specimen");
        return NULL;
    }
    s->core = dem_specimen_create(geometry, &c, err, err_len);
    if (s->core == NULL) {
        free(s);
        return NULL;
    }
    s->base.ops = &spec_ops;
    return &s->base;
}

bool specimen_is_dem(const specimen_t *s)
{
    return s != NULL && s->ops == &spec_ops;
}

int specimen_dem_set_output(specimen_t *sp, const char *dir, double every_s, char *err,
                            size_t err_len)
{
    if (!specimen_is_dem(sp)) {
        snprintf(err, err_len, "VTK snapshots need the DEM specimen");
        return -1;
    }
    dem_spec_t *s = (dem_spec_t *)sp;
    if (dir == NULL || !(every_s > 0.0) || !isfinite(every_s)) {
        s->every_s = 0.0;
        return 0;
    }
    if (strlen(dir) >= sizeof s->dir) {
        snprintf(err, err_len, "snapshot directory name is too long");
        return -1;
    }
    if (make_dirs(dir) != 0) {
        snprintf(err, err_len, "cannot create %s: %s", dir, strerror(errno));
        return -1;
    }
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    dem_specimen_stats_t st;
    dem_specimen_stats(s->core, &st);
    s->every_s = every_s;
    s->next_s = st.time_s; /* the first snapshot at the next step */
    s->output_error[0] = '\0';
    return 0;
}

int specimen_dem_stats(const specimen_t *sp, specimen_dem_stats_t *st)
{
    if (!specimen_is_dem(sp))
        return -1;
    const dem_spec_t *s = (const dem_spec_t *)sp;
    const dem_t *d = dem_specimen_model(s->core);
    *st = (specimen_dem_stats_t){ .wall_s = s->wall_s, .snapshots = s->snapshots,
                                  .simd = dem_simd_name(dem_simd(d)), .threads = dem_threads(d),
                                  .threads_auto = dem_threads_automatic(d),
                                  .threads_share = dem_threads_share(d) };
    dem_specimen_stats(s->core, &st->dem);
    st->realtime_factor = s->wall_s > 0.0 ? st->dem.time_s / s->wall_s : 0.0;
    snprintf(st->output_error, sizeof st->output_error, "%s", s->output_error);
    return 0;
}

const dem_specimen_t *specimen_dem_core(const specimen_t *sp)
{
    return specimen_is_dem(sp) ? ((const dem_spec_t *)sp)->core : NULL;
}

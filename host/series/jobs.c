/* jobs.c - a plan's specimens as `tensile run` jobs (see jobs.h). */
#include "jobs.h"
#include <stdio.h>                          /* snprintf */
#include <stdlib.h>                         /* calloc */
#include <string.h>                         /* strcmp, strncmp */
#include "host/common/settings.h"           /* settings_* */
#include "host/specimen/specimen_material.h" /* material_apply */
#include "lib/rng.h"                        /* rng_* */

void jobs_group_name(const plan_t *p, const int *level, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int f = 0; f < p->factors && used < n; f++)
        used += (size_t)snprintf(buf + used, n - used, "%s%s", f ? "/" : "", p->factor[f].level[level[f]]);
    if (p->factors == 0)
        snprintf(buf, n, "all");
}

/* A standard normal within +/-3, from the specimen's own stream. */
static double scatter_draw(rng_t *r)
{
    for (;;) {
        const double z = rng_gaussian(r);
        if (z >= -3.0 && z <= 3.0)
            return z;
    }
}

typedef struct {
    series_job_t *j;
    size_t used;
} argv_builder_t;

/* One argument, copied into the job's text. */
static int arg(argv_builder_t *b, const char *text, char *err, size_t err_len)
{
    series_job_t *j = b->j;
    const size_t room = sizeof j->buf - b->used, len = strlen(text);
    if (len >= room || j->argc == JOB_MAX_ARGS) {
        snprintf(err, err_len, "specimen %zu: its arguments are too long", j->index);
        return -1;
    }
    memcpy(j->buf + b->used, text, len + 1);
    j->argv[j->argc++] = j->buf + b->used;
    j->argv[j->argc] = NULL;
    b->used += len + 1;
    return 0;
}

static int add_set(argv_builder_t *b, const char *key, const char *value, char *err, size_t err_len)
{
    char kv[PLAN_NAME_MAX + PLAN_VALUE_MAX + 2];
    snprintf(kv, sizeof kv, "%s=%s", key, value);
    return arg(b, "--set", err, err_len) || arg(b, kv, err, err_len) ? -1 : 0;
}

/* The keys the scatter multiplies, and their base values under the job's
 * specimen and keys. */
static int scatter_sets(argv_builder_t *b, const plan_t *p, const settings_t *s, char *err, size_t err_len)
{
    series_job_t *j = b->j;
    if (p->var_modulus == 0.0 && p->var_strength == 0.0)
        return 0;
    static const hparam_id_t dem_modulus[] = { HPARAM_DEM_KN_N_PER_M, HPARAM_DEM_KS_N_PER_M };
    static const hparam_id_t dem_strength[] = { HPARAM_DEM_NBOND_N, HPARAM_DEM_SBOND_N, HPARAM_DEM_PB_SIGMA_MPA,
                                                HPARAM_DEM_PB_TAU_MPA };
    static const hparam_id_t el_modulus[] = { HPARAM_SPECIMEN_MODULUS_MPA };
    static const hparam_id_t el_strength[] = { HPARAM_SPECIMEN_STRENGTH_MPA };
    hparams_t hp = s->hp;
    const hparam_id_t *mk, *sk;
    size_t mn, sn;
    if (strcmp(j->specimen, "dem") == 0 || strncmp(j->specimen, "dem:", 4) == 0) {
        if (material_apply(j->specimen[3] == ':' ? j->specimen + 4 : "", &hp, s->hp_set, err, err_len) != 0)
            return -1;
        mk = dem_modulus, mn = 2, sk = dem_strength, sn = hp.v[HPARAM_DEM_BOND_MODEL] == 1.0 ? 4 : 2;
        if (sn == 4) /* parallel bonds: their own strengths, not the contact bond's */
            sk += 2, sn = 2;
    } else if (strcmp(j->specimen, "elastic") == 0) {
        mk = el_modulus, mn = 1, sk = el_strength, sn = 1;
    } else {
        snprintf(err, err_len, "variability: specimen %s has no material to scatter (dem or elastic only)",
                 j->specimen);
        return -1;
    }
    char text[64];
    for (size_t i = 0; i < mn; i++) {
        snprintf(text, sizeof text, "%.9g", hp.v[mk[i]] * j->modulus_factor);
        if (add_set(b, hparam_table[mk[i]].key, text, err, err_len) != 0)
            return -1;
    }
    for (size_t i = 0; i < sn; i++) {
        snprintf(text, sizeof text, "%.9g", hp.v[sk[i]] * j->strength_factor);
        if (add_set(b, hparam_table[sk[i]].key, text, err, err_len) != 0)
            return -1;
    }
    return 0;
}

static int make_one(const plan_t *p, const char *series_dir, series_job_t *j, char *err, size_t err_len)
{
    argv_builder_t b = { .j = j };
    snprintf(j->dir, sizeof j->dir, "specimens/s%04zu", j->index + 1);
    snprintf(j->specimen, sizeof j->specimen, "%s", p->specimen);
    /* the keys in order: the plan's, then each factor's level's (a later one wins) */
    static settings_t s;
    settings_defaults(&s);
    const plan_kv_t *kv[PLAN_MAX_SETS + PLAN_MAX_FACTORS * PLAN_MAX_LEVEL_SETS];
    size_t nkv = 0;
    for (int i = 0; i < p->sets; i++)
        kv[nkv++] = &p->set[i];
    for (int f = 0; f < p->factors; f++)
        for (int i = 0; i < p->factor[f].sets[j->level[f]]; i++) {
            const plan_kv_t *x = &p->factor[f].set[j->level[f]][i];
            if (strcmp(x->key, "specimen") == 0)
                snprintf(j->specimen, sizeof j->specimen, "%s", x->value);
            else
                kv[nkv++] = x;
        }
    char seed[32], max_time[32], out[4200];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)j->seed);
    snprintf(max_time, sizeof max_time, "%.9g", p->max_time_s);
    snprintf(out, sizeof out, "%s/%s.part", series_dir, j->dir);
    const char *fixed[] = { "run", "--out", out, "--seed", seed, "--specimen", j->specimen,
                            "--max-time", max_time, "--quiet", "--no-plot" };
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
        if (arg(&b, fixed[i], err, err_len) != 0)
            return -1;
    /* one DEM thread per specimen: the series runs specimens side by side
     * instead (any thread count gives the same bits), unless the plan says */
    bool threads_set = false;
    for (size_t i = 0; i < nkv; i++)
        threads_set = threads_set || strcmp(kv[i]->key, "dem_threads") == 0;
    if (!threads_set && add_set(&b, "dem_threads", "1", err, err_len) != 0)
        return -1;
    for (size_t i = 0; i < nkv; i++) {
        char a[PLAN_NAME_MAX + PLAN_VALUE_MAX + 2];
        snprintf(a, sizeof a, "%s=%s", kv[i]->key, kv[i]->value);
        if (settings_assign(&s, a, err, err_len) != 0 || add_set(&b, kv[i]->key, kv[i]->value, err, err_len) != 0)
            return -1;
    }
    /* the scatter: its own stream of the specimen's seed (not the packing's) */
    rng_t r;
    rng_seed(&r, j->seed ^ 0x5ca77e12d0c0ffeeULL);
    const double zm = scatter_draw(&r), zs = scatter_draw(&r);
    j->modulus_factor = 1.0 + p->var_modulus * zm;
    j->strength_factor = 1.0 + p->var_strength * zs;
    return scatter_sets(&b, p, &s, err, err_len);
}

int jobs_make(const plan_t *p, const char *series_dir, series_job_t **jobs, size_t *n, char *err, size_t err_len)
{
    const size_t groups = plan_groups(p), total = groups * (size_t)p->replicates;
    series_job_t *all = calloc(total, sizeof *all);
    if (all == NULL) {
        snprintf(err, err_len, "out of memory for %zu specimens", total);
        return -1;
    }
    for (size_t g = 0, k = 0; g < groups; g++)
        for (int rep = 0; rep < p->replicates; rep++, k++) {
            series_job_t *j = &all[k];
            j->index = k;
            j->group = g;
            j->replicate = rep;
            j->seed = p->seed + k;
            plan_group_levels(p, g, j->level);
            if (make_one(p, series_dir, j, err, err_len) != 0) {
                free(all);
                return -1;
            }
        }
    *jobs = all;
    *n = total;
    return 0;
}

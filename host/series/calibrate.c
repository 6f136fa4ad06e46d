/* calibrate.c - kn and the bond strengths for a target modulus and strength (see calibrate.h). */
#include "calibrate.h"
#include <math.h>                            /* log, exp, fabs, sqrt */
#include <stdio.h>                           /* snprintf */
#include <stdlib.h>                          /* strtod */
#include <string.h>                          /* strcmp */
#include "host/common/csvio.h"               /* csv_in_read */
#include "host/specimen/specimen_material.h" /* material_apply */
#include "runner.h"                          /* runner_run */
#include "stats.h"                           /* stats_summarize */

#define MAX_SEEDS 64
#define MAX_LOG_STEP 0.7 /* at most a factor of 2 per step: a wild Jacobian cannot throw it far */

typedef struct {
    double modulus, strength;
    int have;
} run_values_t;

static int on_row(void *ctx, long line, char **f, int n, char *err, size_t err_len)
{
    (void)line;
    (void)err;
    (void)err_len;
    run_values_t *v = ctx;
    if (n < 2)
        return 0;
    char *end;
    const double x = strtod(f[1], &end);
    if (end == f[1] || *end != '\0')
        return 0;
    if (strcmp(f[0], "modulus") == 0) {
        v->modulus = x;
        v->have |= 1;
    } else if (strcmp(f[0], "tensile_strength") == 0) {
        v->strength = x;
        v->have |= 2;
    }
    return 0;
}

typedef struct {
    void (*progress)(void *ctx, const char *text);
    void *ctx;
    int iteration;
} progress_relay_t;

static void on_run(void *ctx, size_t finished, size_t total)
{
    progress_relay_t *p = ctx;
    char text[128];
    snprintf(text, sizeof text, "iteration %d: %zu of %zu runs", p->iteration, finished, total);
    if (p->progress)
        p->progress(p->ctx, text);
}

/* One iteration: every seed's run with these values, and the means. */
static int evaluate(const calibrate_config_t *c, calibrate_step_t *s, progress_relay_t *relay, int (*stop)(void),
                    int *simulations, char *err, size_t err_len)
{
    static char args[MAX_SEEDS][16][192];
    static char *argv[MAX_SEEDS][20];
    static char dirs[MAX_SEEDS][2048];
    runner_job_t jobs[MAX_SEEDS];
    for (int k = 0; k < c->seeds; k++) {
        const unsigned long long seed = (unsigned long long)(c->first_seed + (uint64_t)k);
        snprintf(dirs[k], sizeof dirs[k], "%.900s/i%02d/s%llu", c->work_dir, s->iteration, seed);
        int a = 0;
        snprintf(args[k][a++], 192, "run");
        snprintf(args[k][a++], 192, "--seed");
        snprintf(args[k][a++], 192, "%llu", seed);
        snprintf(args[k][a++], 192, "--quiet");
        snprintf(args[k][a++], 192, "--no-plot");
        snprintf(args[k][a++], 192, "--set");
        snprintf(args[k][a++], 192, "dem_threads=1");
        snprintf(args[k][a++], 192, "--set");
        snprintf(args[k][a++], 192, "dem_kn_n_per_m=%.17g", s->kn);
        snprintf(args[k][a++], 192, "--set");
        snprintf(args[k][a++], 192, "dem_ks_n_per_m=%.17g", s->ks);
        snprintf(args[k][a++], 192, "--set");
        snprintf(args[k][a++], 192, "dem_nbond_n=%.17g", s->nbond);
        snprintf(args[k][a++], 192, "--set");
        snprintf(args[k][a++], 192, "dem_sbond_n=%.17g", s->sbond);
        int m = 0;
        for (int i = 0; i < a; i++)
            argv[k][m++] = args[k][i];
        /* the specimen and --out: long texts, outside the fixed slots */
        static char spec[MAX_SEEDS][1100], out[MAX_SEEDS][2100];
        snprintf(spec[k], sizeof spec[k], "dem:%s", c->start);
        snprintf(out[k], sizeof out[k], "%.2000s.part", dirs[k]);
        argv[k][m++] = "--specimen";
        argv[k][m++] = spec[k];
        argv[k][m++] = "--out";
        argv[k][m++] = out[k];
        argv[k][m] = NULL;
        jobs[k].argv = argv[k];
        jobs[k].dir = dirs[k];
    }
    runner_result_t rr;
    relay->iteration = s->iteration;
    if (runner_run(c->exe, jobs, (size_t)c->seeds, c->parallel, on_run, relay, stop, &rr) != 0) {
        snprintf(err, err_len, "%s", rr.first_failure);
        return -1;
    }
    *simulations += c->seeds;
    double e[MAX_SEEDS], st[MAX_SEEDS];
    for (int k = 0; k < c->seeds; k++) {
        char path[2200];
        snprintf(path, sizeof path, "%.2000s/results.csv", dirs[k]);
        run_values_t v = { 0 };
        if (csv_in_read(path, 1 << 20, on_row, &v, err, err_len) != 0)
            return -1;
        if (v.have != 3) {
            snprintf(err, err_len, "%s: no modulus or tensile_strength", path);
            return -1;
        }
        e[k] = v.modulus;
        st[k] = v.strength;
    }
    stats_summary_t se, ss;
    stats_summarize(e, (size_t)c->seeds, &se);
    stats_summarize(st, (size_t)c->seeds, &ss);
    s->modulus_mpa = se.mean;
    s->modulus_sd = se.sd;
    s->strength_mpa = ss.mean;
    s->strength_sd = ss.sd;
    s->runs = c->seeds;
    return 0;
}

static double worst_error(const calibrate_config_t *c, const calibrate_step_t *s)
{
    const double a = fabs(s->modulus_mpa / c->modulus_mpa - 1.0), b = fabs(s->strength_mpa / c->strength_mpa - 1.0);
    return a > b ? a : b;
}

int calibrate_run(const calibrate_config_t *c, void (*progress)(void *ctx, const char *text), void *ctx,
                  int (*stop)(void), calibrate_result_t *r, char *err, size_t err_len)
{
    memset(r, 0, sizeof *r);
    if (c->seeds < 1 || c->seeds > MAX_SEEDS || c->max_iterations < 1 ||
        c->max_iterations > (int)(sizeof r->step / sizeof r->step[0])) {
        snprintf(err, err_len, "seeds 1..%d and iterations 1..%zu", MAX_SEEDS, sizeof r->step / sizeof r->step[0]);
        return -1;
    }
    hparams_t hp;
    hparams_defaults(&hp);
    if (material_apply(c->start, &hp, NULL, err, err_len) != 0)
        return -1;
    if (hp.v[HPARAM_DEM_BOND_MODEL] != 0.0) {
        snprintf(err, err_len, "%s: parallel bonds are not calibrated (contact bonds only)", c->start);
        return -1;
    }
    const double ks_ratio = hp.v[HPARAM_DEM_KS_N_PER_M] / hp.v[HPARAM_DEM_KN_N_PER_M];
    const double sb_ratio = hp.v[HPARAM_DEM_SBOND_N] / hp.v[HPARAM_DEM_NBOND_N];
    /* x = (ln kn, ln nbond), y = (ln E, ln S); J = dy/dx, the identity at first */
    double x[2] = { log(hp.v[HPARAM_DEM_KN_N_PER_M]), log(hp.v[HPARAM_DEM_NBOND_N]) };
    double jac[2][2] = { { 1, 0 }, { 0, 1 } }, y_prev[2] = { 0, 0 }, x_prev[2] = { 0, 0 };
    const double target[2] = { log(c->modulus_mpa), log(c->strength_mpa) };
    progress_relay_t relay = { .progress = progress, .ctx = ctx };
    int best = -1;
    for (int it = 0; it < c->max_iterations; it++) {
        calibrate_step_t *s = &r->step[r->steps];
        memset(s, 0, sizeof *s);
        s->iteration = it + 1;
        s->kn = exp(x[0]);
        s->ks = s->kn * ks_ratio;
        s->nbond = exp(x[1]);
        s->sbond = s->nbond * sb_ratio;
        if (evaluate(c, s, &relay, stop, &r->simulations, err, err_len) != 0)
            return -1;
        r->steps++;
        if (best < 0 || worst_error(c, s) < worst_error(c, &r->step[best]))
            best = r->steps - 1;
        if (progress) {
            char text[256];
            snprintf(text, sizeof text,
                     "iteration %d: kn %.4g N/m, n-bond %.4g N: modulus %.4g MPa (%+.2f %%), strength %.4g MPa (%+.2f %%)",
                     s->iteration, s->kn, s->nbond, s->modulus_mpa, 100.0 * (s->modulus_mpa / c->modulus_mpa - 1.0),
                     s->strength_mpa, 100.0 * (s->strength_mpa / c->strength_mpa - 1.0));
            progress(ctx, text);
        }
        if (worst_error(c, s) <= c->tol) {
            r->converged = 1;
            break;
        }
        const double y[2] = { log(s->modulus_mpa), log(s->strength_mpa) };
        if (it > 0) {
            /* Broyden: J += (dy - J dx) dx^T / (dx^T dx) */
            const double dx[2] = { x[0] - x_prev[0], x[1] - x_prev[1] };
            const double dy[2] = { y[0] - y_prev[0], y[1] - y_prev[1] };
            const double dd = dx[0] * dx[0] + dx[1] * dx[1];
            if (dd > 1e-12)
                for (int i = 0; i < 2; i++) {
                    const double resid = dy[i] - (jac[i][0] * dx[0] + jac[i][1] * dx[1]);
                    for (int j = 0; j < 2; j++)
                        jac[i][j] += resid * dx[j] / dd;
                }
        }
        /* Newton: dx = J^-1 (target - y), bounded; back to the identity if J is singular */
        double det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        if (!(fabs(det) > 0.05)) {
            jac[0][0] = jac[1][1] = 1;
            jac[0][1] = jac[1][0] = 0;
            det = 1;
        }
        const double ry[2] = { target[0] - y[0], target[1] - y[1] };
        double step[2] = { (jac[1][1] * ry[0] - jac[0][1] * ry[1]) / det, (-jac[1][0] * ry[0] + jac[0][0] * ry[1]) / det };
        for (int i = 0; i < 2; i++) {
            if (step[i] > MAX_LOG_STEP)
                step[i] = MAX_LOG_STEP;
            if (step[i] < -MAX_LOG_STEP)
                step[i] = -MAX_LOG_STEP;
            x_prev[i] = x[i];
            y_prev[i] = y[i];
            x[i] += step[i];
        }
    }
    if (best < 0) { /* no iteration ran (max_iterations is checked above) */
        snprintf(err, err_len, "no iteration ran");
        return -1;
    }
    const calibrate_step_t *b = &r->step[best];
    r->material = hp;
    r->material.v[HPARAM_DEM_KN_N_PER_M] = b->kn;
    r->material.v[HPARAM_DEM_KS_N_PER_M] = b->ks;
    r->material.v[HPARAM_DEM_NBOND_N] = b->nbond;
    r->material.v[HPARAM_DEM_SBOND_N] = b->sbond;
    return r->converged ? 0 : 1;
}

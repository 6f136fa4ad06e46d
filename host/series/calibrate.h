/* calibrate.h - the DEM micro-parameters that make the specimen match a
 * target modulus and strength as the firmware measures them through the
 * whole machine, averaged over a set of packing seeds (docs/series.md).
 *
 * Two unknowns, kn (ks keeping its ratio to kn) and the bond strengths
 * (n-bond and s-bond keeping theirs), against two measured means, the
 * modulus and the tensile strength. In a network of linear springs the
 * modulus goes with kn and the strength with the bonds' strength, so the
 * first step takes E ~ kn and S ~ bond (a Newton step in logarithms with the
 * identity as its Jacobian); every later step uses the Jacobian that Broyden's
 * update learns from the steps taken (the machine's toe, grips and analysis
 * bend those laws a little, and couple them). Each iteration is one `tensile
 * run` per seed, so a calibration costs at most max_iterations x seeds
 * simulations; it stops as soon as both means are within tol. */
#ifndef CALIBRATE_H
#define CALIBRATE_H

#include <stddef.h>              /* size_t */
#include <stdint.h>              /* uint64_t */
#include "host/common/hparams.h" /* hparams_t */

typedef struct {
    char start[1024];       /* the material to start from: preset or file ("fresh") */
    double modulus_mpa, strength_mpa; /* the targets */
    uint64_t first_seed;
    int seeds;              /* default 8 */
    int max_iterations;     /* default 6 */
    double tol;             /* relative, default 0.005 */
    int parallel;           /* runs at a time */
    char work_dir[1024];    /* every run's files: WORK/iNN/sSEED, kept (a rerun resumes) */
    char exe[4096];         /* the tensile program */
} calibrate_config_t;

typedef struct {
    int iteration;          /* 1, 2, ... */
    double kn, ks, nbond, sbond;
    double modulus_mpa, strength_mpa; /* the means over the seeds */
    double modulus_sd, strength_sd;
    int runs;               /* runs in the means */
} calibrate_step_t;

typedef struct {
    calibrate_step_t step[32];
    int steps;
    int simulations;        /* runs done (or found done) */
    int converged;
    hparams_t material;     /* the DEM keys of the best step */
} calibrate_result_t;

/* progress(ctx, text) after every run and every iteration (NULL: none). 0
 * when converged, 1 when the iterations ran out (result holds the best step),
 * -1 with a message (a run that failed, a bad start material). */
int calibrate_run(const calibrate_config_t *c, void (*progress)(void *ctx, const char *text), void *ctx,
                  int (*stop)(void), calibrate_result_t *r, char *err, size_t err_len);

#endif /* CALIBRATE_H */

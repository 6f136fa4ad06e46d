/* specimen_elastic.c - the linear-elastic, brittle dumb-bell (see specimen_elastic.h). */
#include "specimen_elastic.h"
#include <math.h>    /* isfinite */
#include <stdbool.h> /* bool */
#include <stdio.h>   /* snprintf */
#include <stdlib.h>  /* calloc, free */

typedef struct {
    specimen_t base;       /* first, so a specimen_t * is this struct's address */
    double stiffness_n_per_m;
    double neck_area_m2;
    double strength_pa;
    bool broken;
} elastic_t;

static double elastic_step(specimen_t *s, double elongation_m, double dt_s)
{
    (void)dt_s; /* no rate dependence, no inertia */
    elastic_t *e = (elastic_t *)s;
    if (e->broken)
        return 0.0;
    double force_n = e->stiffness_n_per_m * elongation_m;
    /* Compare the stress itself, not a precomputed break force, so that
     * "breaks at the strength" holds to the last bit of F / A. */
    if (force_n / e->neck_area_m2 >= e->strength_pa) {
        e->broken = true;
        return 0.0;
    }
    return force_n;
}

static double elastic_stiffness(const specimen_t *s)
{
    const elastic_t *e = (const elastic_t *)s;
    return e->broken ? 0.0 : e->stiffness_n_per_m;
}

static bool elastic_broken(const specimen_t *s)
{
    return ((const elastic_t *)s)->broken;
}

static void elastic_destroy(specimen_t *s)
{
    free(s);
}

static const specimen_ops_t elastic_ops = {
    .name = "elastic",
    .step = elastic_step,
    .stiffness = elastic_stiffness,
    .broken = elastic_broken,
    .destroy = elastic_destroy,
};

specimen_t *specimen_elastic_create(const dumbbell_t *g, double modulus_pa, double strength_pa,
                                    char *err, size_t err_len)
{
    if (dumbbell_check(g, err, err_len) != 0)
        return NULL;
    if (!(modulus_pa > 0.0) || !isfinite(modulus_pa)) {
        snprintf(err, err_len, "specimen modulus must be a positive number (got %g MPa)",
                 modulus_pa * 1e-6);
        return NULL;
    }
    if (!(strength_pa > 0.0) || !isfinite(strength_pa)) {
        snprintf(err, err_len, "specimen strength must be a positive number (got %g MPa)",
                 strength_pa * 1e-6);
        return NULL;
    }
    elastic_t *e = calloc(1, sizeof *e);
    if (e == NULL) {
        snprintf(err, err_len, "out of memory for the elastic specimen");
        return NULL;
    }
    e->base.ops = &elastic_ops;
    e->stiffness_n_per_m = 1.0 / dumbbell_compliance(g, modulus_pa);
    e->neck_area_m2 = dumbbell_neck_area(g);
    e->strength_pa = strength_pa;
    e->broken = false;
    return &e->base;
}

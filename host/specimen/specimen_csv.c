/* specimen_csv.c - a specimen that replays a curve (see specimen_csv.h). */
#include "specimen_csv.h"
#include <math.h>      /* INFINITY */
#include <stdbool.h>   /* bool */
#include <stdio.h>     /* snprintf */
#include <stdlib.h>    /* calloc */
#include "csv_curve.h" /* csv_curve_load */

/* Where a replayed curve ruptures. A curve that ends at zero force ends in a
 * fall: from its last maximum the force only goes down. That fall is the crack
 * running, and a crack does not close again: once the grips are on it, the
 * specimen breaks as soon as they stop pulling (the controller's stop after it
 * has seen the break) or the force reaches zero. A curve that ends loaded
 * breaks past its last point. Before the fall the curve is elastic: coming
 * back, the force follows it down. */
#define TURN_BACK_M 1e-9 /* a step back larger than this is the grips returning */

typedef struct {
    specimen_t base;
    csv_curve_t curve;
    size_t segment;    /* the segment of the last elongation: a search hint */
    double fall_m;     /* elongation where the final fall begins; +inf if none */
    double furthest_m; /* the furthest the grips have pulled it */
    bool broken;
} csv_specimen_t;

static double segment_slope(const csv_curve_t *c, size_t i)
{
    return (c->force_n[i + 1] - c->force_n[i]) / (c->elongation_m[i + 1] - c->elongation_m[i]);
}

static double csv_step(specimen_t *s, double u, double dt_s)
{
    csv_specimen_t *cs = (csv_specimen_t *)s;
    const csv_curve_t *c = &cs->curve;
    (void)dt_s;
    const bool on_the_fall = cs->furthest_m >= cs->fall_m;
    if (cs->broken || u > c->elongation_m[c->count - 1] || (on_the_fall && u < cs->furthest_m - TURN_BACK_M)) {
        cs->broken = true;
        return 0.0;
    }
    cs->furthest_m = u > cs->furthest_m ? u : cs->furthest_m;
    /* the grips move a little each tick: walk from the last segment */
    size_t i = cs->segment;
    while (i + 2 < c->count && u > c->elongation_m[i + 1])
        i++;
    while (i > 0 && u < c->elongation_m[i])
        i--;
    cs->segment = i;
    const double f = c->force_n[i] + segment_slope(c, i) * (u - c->elongation_m[i]);
    if (cs->furthest_m >= cs->fall_m && f <= 0.0) {
        cs->broken = true; /* the fall has reached zero: the halves are apart */
        return 0.0;
    }
    return f;
}

static double csv_stiffness(const specimen_t *s)
{
    const csv_specimen_t *cs = (const csv_specimen_t *)s;
    if (cs->broken)
        return 0.0;
    double k = segment_slope(&cs->curve, cs->segment);
    /* a falling segment is a force source to the chain solver (it needs k >= 0) */
    return k > 0.0 ? k : 0.0;
}

static bool csv_broken(const specimen_t *s)
{
    return ((const csv_specimen_t *)s)->broken;
}

static void csv_destroy(specimen_t *s)
{
    csv_specimen_t *cs = (csv_specimen_t *)s;
    csv_curve_free(&cs->curve);
    free(cs);
}

static const specimen_ops_t csv_ops = {
    .name = "csv", .step = csv_step, .stiffness = csv_stiffness, .broken = csv_broken, .destroy = csv_destroy,
};

specimen_t *specimen_csv_create(const char *path, char *err, size_t err_len)
{
    csv_specimen_t *cs = calloc(1, sizeof *cs);
    if (!cs) {
        snprintf(err, err_len, "out of memory");
        return NULL;
    }
    if (csv_curve_load(&cs->curve, path, err, err_len) != 0) {
        free(cs);
        return NULL;
    }
    /* The final fall: back from a last point at zero force while the force
     * rises going back; its top is the last maximum. */
    const csv_curve_t *c = &cs->curve;
    cs->fall_m = INFINITY;
    if (c->force_n[c->count - 1] <= 0.0) {
        size_t top = c->count - 1;
        while (top > 0 && c->force_n[top - 1] >= c->force_n[top])
            top--;
        if (c->force_n[top] > 0.0)
            cs->fall_m = c->elongation_m[top];
    }
    cs->base.ops = &csv_ops;
    return &cs->base;
}

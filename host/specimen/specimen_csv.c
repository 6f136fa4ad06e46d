/* specimen_csv.c - a specimen that replays a curve (see specimen_csv.h). */
#include "specimen_csv.h"
#include <math.h>      /* INFINITY */
#include <stdbool.h>   /* bool */
#include <stdio.h>     /* snprintf */
#include <stdlib.h>    /* calloc */
#include "csv_curve.h" /* csv_curve_load */

/* Where a replayed curve ruptures. A curve whose tail stays below a tenth of
 * its peak (a measured one's noise included) ends in a fall: from the top of
 * the descent into that tail the force goes down. That fall is the crack
 * running, and a crack does not close again: once the grips are on it, the
 * specimen breaks as soon as they stop pulling (the controller's stop after
 * it has seen the break) or the force reaches zero. A curve that ends loaded
 * breaks past its last point. Before the fall the curve is elastic: coming
 * back, the force follows it down. */
#define TAIL_SHARE 0.1  /* of the peak: below it, the specimen has parted */
#define FALL_DEPTH 0.05 /* of the peak: the fall's top is the highest point before the tail
                         * that no fall this deep separates from it (noise is shallower) */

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
    if (cs->broken || u > c->elongation_m[c->count - 1] || (on_the_fall && !(u > cs->furthest_m))) {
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
    /* The final fall: the tail is the run of points at the end below a
     * tenth of the peak; back from it, the highest point reached before the
     * force has gone FALL_DEPTH below it is the top of the descent. */
    const csv_curve_t *c = &cs->curve;
    double peak = 0.0;
    for (size_t k = 0; k < c->count; k++)
        peak = c->force_n[k] > peak ? c->force_n[k] : peak;
    cs->fall_m = INFINITY;
    size_t tail = c->count;
    while (tail > 0 && c->force_n[tail - 1] < TAIL_SHARE * peak)
        tail--;
    if (peak > 0.0 && tail < c->count && tail > 0) {
        size_t top = tail - 1; /* the last point at or above a tenth of the peak */
        double best = c->force_n[top];
        for (size_t k = top; k-- > 0;) {
            if (c->force_n[k] > best) {
                best = c->force_n[k];
                top = k;
            } else if (c->force_n[k] < best - FALL_DEPTH * peak) {
                break;
            }
        }
        cs->fall_m = c->elongation_m[top];
    }
    cs->base.ops = &csv_ops;
    return &cs->base;
}

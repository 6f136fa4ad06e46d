/* dem_threads.c - the automatic thread count of the step (config threads 0),
 * and the wall clock it measures the steps with. */
#include <stdbool.h>        /* bool */
#include <time.h>           /* clock_gettime */
#include "dem_internal.h"   /* struct dem, dem_thread_adapt_t, ADAPT_* */

double dem_wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* With threads left to the model (0), every thread or one, whichever steps
 * faster now: on a busy machine a thread that waits at every pass for a core
 * makes the step many times slower than one thread alone. Only the speed
 * changes: any count gives the same bits. */
void dem_threads_adapt(dem_t *d, long nsteps, double seconds)
{
    dem_thread_adapt_t *a = &d->adapt;
    const int k = d->threads > 1, other = !k;
    a->steps_on[k] += (uint64_t)nsteps;
    a->win_s += seconds;
    a->win_steps += (uint64_t)nsteps;
    const bool known = a->cost_s[other] > 0.0;
    const bool hopeless = a->trying && known && a->win_s > 2.0 * a->cost_s[other] * (double)a->win_steps;
    if (!hopeless && a->win_steps < (a->trying ? ADAPT_TRY_STEPS : a->use_steps))
        return;
    a->cost_s[k] = a->win_s / (double)a->win_steps;
    a->win_s = 0.0;
    a->win_steps = 0;
    if (!a->trying) { /* a long window ended: try the other count */
        a->trying = true;
        d->threads = other ? d->threads_max : 1;
        return;
    }
    if (!known) { /* the first window: now measure the other count */
        d->threads = other ? d->threads_max : 1;
        return;
    }
    /* A try ended: keep the faster count, and wait longer after a losing try. */
    const bool won = a->cost_s[k] < a->cost_s[other];
    const int best = won ? k : other;
    a->use_steps = won ? ADAPT_USE_STEPS
                       : (a->use_steps * 2 > ADAPT_USE_MAX ? ADAPT_USE_MAX : a->use_steps * 2);
    a->trying = false;
    d->threads = best ? d->threads_max : 1;
}

/* plant_timing.c - the plant's tick budget: the probe before the test, the accounting during it (see plant_timing.h). */
#include "plant_timing.h"
#include <stdlib.h> /* qsort */
#include <string.h> /* memset */
#include <time.h>   /* clock_gettime, CLOCK_THREAD_CPUTIME_ID */

void plant_timing_init(plant_timing_t *t, int64_t period_ns, bool stepped)
{
    memset(t, 0, sizeof *t);
    t->period_ns = period_ns;
    t->stepped = stepped;
    paced_hist_init(&t->step);
    paced_hist_init(&t->answer);
}

void plant_timing_empty(plant_timing_t *t)
{
    t->idle = true;
}

void plant_timing_sync(plant_timing_t *t, int64_t now_ns)
{
    /* Queued: taken without the port running dry since the last answer, so it
     * was there when that answer went out. It came one period after the SYNC
     * before it (the firmware's pace), and certainly not after now. */
    bool queued = !t->stepped && t->have_arrival && !t->idle;
    int64_t arrival = now_ns;
    if (queued) {
        t->queued++;
        int64_t due = t->arrival_ns + t->period_ns;
        if (due < arrival)
            arrival = due;
    }
    t->arrival_ns = arrival;
    t->have_arrival = true;
    t->taken_ns = now_ns;
    t->in_step = true;
}

int64_t plant_timing_sensor(plant_timing_t *t, int64_t now_ns)
{
    if (!t->in_step)
        return -1;
    t->in_step = false;
    t->idle = false;
    int64_t step = now_ns - t->taken_ns, answer = now_ns - t->arrival_ns;
    paced_hist_add(&t->step, step);
    paced_hist_add(&t->answer, answer);
    if (step > t->period_ns)
        t->overruns++;
    if (!t->stepped && answer >= t->period_ns)
        t->late++;
    if (!t->stepped && answer > t->behind_max_ns) /* stepped, the firmware waits: nobody is behind */
        t->behind_max_ns = answer;
    return answer;
}

/* ---- the probe -------------------------------------------------------------------- */
const char *plant_probe_verdict_name(plant_probe_verdict_t v)
{
    switch (v) {
    case PLANT_PROBE_FITS: return "fits";
    case PLANT_PROBE_TIGHT: return "tight";
    default: return "too slow";
    }
}

void plant_probe_judge(plant_probe_t *p)
{
    int64_t b = p->budget_us;
    int64_t refuse = p->fifo ? PLANT_PROBE_REFUSE_PCT : PLANT_PROBE_REFUSE_PCT_OTHER;
    /* percentiles are rounded up to the whole us: compare with >, not >= */
    if (p->wall.p50_us * 100 > b * refuse)
        p->verdict = PLANT_PROBE_TOO_SLOW;
    else if (!p->fifo || p->wall.p50_us * 100 > b * (int64_t)PLANT_PROBE_TIGHT_PCT || p->wall.p99_us > b)
        p->verdict = PLANT_PROBE_TIGHT;
    else
        p->verdict = PLANT_PROBE_FITS;
    /* wall half as long again as the CPU time: the processor went to others
     * (not said where the CPU clock shows under a tenth of the wall time: a
     * guest such as UML, whose thread CPU clock does not count its steps) */
    p->shared = p->wall.p50_us * 2 > p->cpu.p50_us * 3 && p->wall.p50_us > 20 &&
                p->cpu.p50_us * 10 > p->wall.p50_us;
}

static int64_t clock_ns(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Exact nearest-rank percentiles of n sorted times, rounded up to whole us as
 * paced_hist_summary() rounds them (a 20 ms step is not its overflow bucket). */
static void summarize(int64_t *ns, uint32_t n, paced_summary_t *out)
{
    memset(out, 0, sizeof *out);
    out->count = n;
    if (n == 0)
        return;
    qsort(ns, n, sizeof *ns, cmp_i64);
    out->p50_us = ns[(n * 50U + 99U) / 100U - 1U] / 1000 + 1;
    out->p99_us = ns[(n * 99U + 99U) / 100U - 1U] / 1000 + 1;
    out->max_us = (ns[n - 1] + 999) / 1000;
}

void plant_probe_run(plant_probe_t *out, plant_t *p, double velocity_m_per_s, int64_t budget_ns, bool fifo)
{
    int64_t wall[PLANT_PROBE_STEPS], cpu[PLANT_PROBE_STEPS];
    int64_t start = clock_ns(CLOCK_MONOTONIC);
    uint32_t n = 0;
    while (n < PLANT_PROBE_STEPS && clock_ns(CLOCK_MONOTONIC) - start < PLANT_PROBE_MAX_NS) {
        int64_t w0 = clock_ns(CLOCK_MONOTONIC), c0 = clock_ns(CLOCK_THREAD_CPUTIME_ID);
        plant_command(p, velocity_m_per_s, true); /* every tick, as the firmware does (the drive's watchdog) */
        plant_step(p, 1e-3);
        cpu[n] = clock_ns(CLOCK_THREAD_CPUTIME_ID) - c0;
        wall[n] = clock_ns(CLOCK_MONOTONIC) - w0;
        n++;
    }
    memset(out, 0, sizeof *out);
    out->steps = n;
    summarize(wall, n, &out->wall);
    summarize(cpu, n, &out->cpu);
    out->budget_us = budget_ns / 1000;
    out->fifo = fifo;
    plant_probe_judge(out);
}

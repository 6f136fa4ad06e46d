/* paced.c - wall-clock ticks, their lateness and the real-time scheduling (see paced.h). */
#define _GNU_SOURCE   /* sched_setaffinity, CPU_SET */
#include "paced.h"
#include <errno.h>    /* errno, EINTR */
#include <sched.h>    /* sched_setscheduler, SCHED_FIFO, sched_setaffinity */
#include <string.h>   /* memset */
#include <sys/mman.h> /* mlockall, munlockall */
#include <time.h>     /* clock_nanosleep, clock_gettime */

void paced_hist_init(paced_hist_t *h)
{
    memset(h, 0, sizeof *h);
}

void paced_hist_add(paced_hist_t *h, int64_t ns)
{
    if (ns < 0)
        ns = 0; /* woken early cannot happen with TIMER_ABSTIME; a made-up time may */
    int64_t us = ns / 1000;
    h->bucket[us >= (int64_t)PACED_HIST_US ? PACED_HIST_US : (uint32_t)us]++;
    h->count++;
    h->sum_ns += ns;
    if (ns > h->max_ns)
        h->max_ns = ns;
}

int64_t paced_hist_percentile_us(const paced_hist_t *h, uint32_t pct)
{
    if (h->count == 0 || pct == 0 || pct > 100)
        return 0;
    /* nearest rank: the smallest value with at least ceil(pct% of count) at or below it */
    uint64_t rank = (h->count * pct + 99U) / 100U;
    uint64_t seen = 0;
    for (uint32_t k = 0; k < PACED_HIST_US; k++) {
        seen += h->bucket[k];
        if (seen >= rank)
            return (int64_t)k + 1; /* the bucket's top: never understated */
    }
    return (h->max_ns + 999) / 1000; /* in the overflow bucket: the max bounds it */
}

void paced_hist_summary(const paced_hist_t *h, paced_summary_t *out)
{
    out->count = h->count;
    out->p50_us = paced_hist_percentile_us(h, 50);
    out->p99_us = paced_hist_percentile_us(h, 99);
    out->max_us = (h->max_ns + 999) / 1000;
}

void paced_init(paced_t *p, int64_t period_ns, int64_t now_ns)
{
    memset(p, 0, sizeof *p);
    p->period_ns = period_ns;
    p->next_ns = now_ns + period_ns;
    paced_hist_init(&p->lateness);
}

paced_tick_t paced_account(paced_t *p, int64_t now_ns)
{
    paced_tick_t t = { .late_ns = now_ns - p->next_ns, .missed = 0 };
    if (t.late_ns < 0)
        t.late_ns = 0;
    /* Woken k whole periods late: deadlines next+period .. next+k*period have
     * passed too. This tick serves the last of them; the others are missed. */
    int64_t k = t.late_ns / p->period_ns;
    t.missed = (uint32_t)k;
    p->missed += (uint64_t)k;
    p->next_ns += (k + 1) * p->period_ns;
    p->ticks++;
    paced_hist_add(&p->lateness, t.late_ns);
    return t;
}

int64_t paced_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

paced_tick_t paced_wait(paced_t *p)
{
    struct timespec at = { .tv_sec = p->next_ns / 1000000000, .tv_nsec = p->next_ns % 1000000000 };
    /* An absolute deadline: a signal's EINTR just sleeps again to the same one. */
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, NULL) == EINTR) {
    }
    return paced_account(p, paced_now_ns());
}

void paced_rt_enter(paced_rt_t *rt, int priority)
{
    memset(rt, 0, sizeof *rt);
    struct sched_param sp = { .sched_priority = priority };
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0)
        rt->fifo = true;
    else
        rt->fifo_errno = errno;
    /* Locked memory: no page fault in the loop (the stack and heap are touched
     * already; MCL_FUTURE covers what comes). */
#if defined(__SANITIZE_ADDRESS__)
    /* Under AddressSanitizer (make SAN=1) its terabytes of shadow memory are
     * mapped: locking them all is no test of anything. */
    rt->lock_errno = ENOTSUP;
#else
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
        rt->locked = true;
    else
        rt->lock_errno = errno;
#endif
}

void paced_rt_leave(const paced_rt_t *rt)
{
    if (rt->locked)
        munlockall();
    if (rt->fifo) {
        struct sched_param sp = { .sched_priority = 0 };
        sched_setscheduler(0, SCHED_OTHER, &sp);
    }
}

int paced_pin_cpu(int cpu)
{
    if (cpu < 0 || cpu >= CPU_SETSIZE)
        return EINVAL;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return sched_setaffinity(0, sizeof set, &set) == 0 ? 0 : errno;
}

/* paced.h - ticks on the wall clock, as on a controller board: hardware-in-the-loop pacing.
 *
 * paced_wait() sleeps until the next deadline with clock_nanosleep(TIMER_ABSTIME)
 * on CLOCK_MONOTONIC, so that the deadlines never drift by the time a tick
 * takes, and records how late it woke. A wake-up a whole period or more past
 * its deadline has missed those deadlines: they are counted and skipped (the
 * next deadline is the first one still ahead), never run in a burst.
 * paced_rt_enter() asks for SCHED_FIFO and mlockall() where the process may
 * have them (root or CAP_SYS_NICE / CAP_IPC_LOCK) and says which it got.
 *
 * The bookkeeping (paced_account, paced_hist_*) takes times as arguments and
 * reads no clock, so tests drive it with made-up times. */
#ifndef PACED_H
#define PACED_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* int64_t, uint32_t, uint64_t */

#define PACED_HIST_US 4096U /* 1 us buckets; later values share one overflow bucket */

/* A distribution of durations: 1 us buckets, exact count, max and sum. */
typedef struct {
    uint32_t bucket[PACED_HIST_US + 1]; /* [k us, k+1 us); the last: PACED_HIST_US us and more */
    uint64_t count;
    int64_t max_ns;
    int64_t sum_ns;
} paced_hist_t;

typedef struct {
    int64_t p50_us, p99_us, max_us; /* percentiles rounded up to the bucket's top */
    uint64_t count;
} paced_summary_t;

void paced_hist_init(paced_hist_t *h);
void paced_hist_add(paced_hist_t *h, int64_t ns); /* negative counts as 0 */
/* Nearest-rank percentile (0 < pct <= 100): the top of the bucket that holds it, in us. */
int64_t paced_hist_percentile_us(const paced_hist_t *h, uint32_t pct);
void paced_hist_summary(const paced_hist_t *h, paced_summary_t *out);

typedef struct {
    int64_t period_ns;    /* 1 000 000: the 1 kHz tick */
    int64_t next_ns;      /* the next deadline, CLOCK_MONOTONIC */
    uint64_t ticks;       /* deadlines met (a tick ran for each) */
    uint64_t missed;      /* deadlines skipped */
    paced_hist_t lateness;
} paced_t;

/* What one wake-up found. */
typedef struct {
    int64_t late_ns;  /* past the deadline it was woken for */
    uint32_t missed;  /* whole periods late: deadlines skipped */
} paced_tick_t;

/* Start the clock: the first deadline is one period after now_ns. */
void paced_init(paced_t *p, int64_t period_ns, int64_t now_ns);
/* Book a wake-up at now_ns for the deadline p->next_ns and move to the next one. */
paced_tick_t paced_account(paced_t *p, int64_t now_ns);
/* Sleep until the next deadline (TIMER_ABSTIME), then paced_account(). */
paced_tick_t paced_wait(paced_t *p);
/* CLOCK_MONOTONIC in ns. */
int64_t paced_now_ns(void);

/* Real-time scheduling for this process, where permitted. */
typedef struct {
    bool fifo;      /* SCHED_FIFO granted */
    bool locked;    /* mlockall(MCL_CURRENT | MCL_FUTURE) granted */
    int fifo_errno; /* why not, when not */
    int lock_errno;
} paced_rt_t;

void paced_rt_enter(paced_rt_t *rt, int priority);
void paced_rt_leave(const paced_rt_t *rt);
/* Keep this process on one CPU (sched_setaffinity): a paced node on a core of
 * its own is not kept waiting by the others. 0, or an errno. */
int paced_pin_cpu(int cpu);

#endif /* PACED_H */

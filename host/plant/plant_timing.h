/* plant_timing.h - does the plant keep the firmware's tick? Its cost before the test, its overruns during it.
 *
 * In separate processes the firmware ticks on the wall clock and the plant must
 * answer each SYNC with its SENSOR frame before the next tick: one physics
 * step per tick, the tick (1 ms at --rate 1000) its budget. Two measures:
 *
 * - Before the test (plant_probe_*): a few steps of a throwaway copy of the
 *   specimen, pulled at the test speed, timed on the wall clock and on the
 *   thread's CPU clock; the verdict compares their median and p99 with the
 *   budget, so a plant that cannot keep up says so before it joins the bus
 *   rather than by a stall halfway through the test.
 * - During the test (plant_timing_*): for each SYNC, the step time (SYNC taken
 *   off the port to SENSOR sent: the plant's own work) and the answer time
 *   (SYNC arrived to SENSOR sent). A SYNC that was already waiting when the
 *   plant answered the one before was queued: the plant was behind. Its arrival
 *   is then estimated as one period after the previous SYNC's (never after it
 *   was taken), since the firmware sends one per tick; a tick the firmware
 *   itself missed makes that estimate early, so the lag is never understated.
 *
 * The bookkeeping takes times as arguments and reads no clock (tests drive it
 * with made-up times); plant_probe_run() is the one part that reads clocks. */
#ifndef PLANT_TIMING_H
#define PLANT_TIMING_H

#include <stdbool.h>           /* bool */
#include <stdint.h>            /* int64_t, uint32_t, uint64_t */
#include "host/common/paced.h" /* paced_hist_t */
#include "plant.h"             /* plant_t */

/* ---- during the test --------------------------------------------------------- */
typedef struct {
    int64_t period_ns;      /* the firmware's tick on the wall clock: the budget */
    bool stepped;           /* the firmware waits for each SENSOR: nothing queues */
    paced_hist_t step;      /* SYNC taken -> SENSOR sent */
    paced_hist_t answer;    /* SYNC arrived -> SENSOR sent */
    uint64_t overruns;      /* steps longer than the period */
    uint64_t late;          /* answers sent a period or more after their SYNC arrived */
    uint64_t queued;        /* SYNCs that came while an earlier one was being stepped */
    int64_t behind_max_ns;  /* the longest answer time (0 when stepped) */
    /* state */
    bool idle;              /* the port was found empty since the last SENSOR */
    bool in_step;           /* a SYNC is being stepped */
    bool have_arrival;
    int64_t taken_ns, arrival_ns;
} plant_timing_t;

void plant_timing_init(plant_timing_t *t, int64_t period_ns, bool stepped);
/* The port had nothing more to give. */
void plant_timing_empty(plant_timing_t *t);
/* A SYNC was taken off the port at now_ns. */
void plant_timing_sync(plant_timing_t *t, int64_t now_ns);
/* Its SENSOR went out at now_ns; returns that answer's time (SYNC arrived to
 * now), or -1 when no SYNC was being stepped. */
int64_t plant_timing_sensor(plant_timing_t *t, int64_t now_ns);

/* ---- before the test ----------------------------------------------------------- */
typedef enum {
    PLANT_PROBE_FITS = 0,  /* SCHED_FIFO, the median step under half the budget, p99 inside it */
    PLANT_PROBE_TIGHT,     /* it fits, with little room for the host's stalls */
    PLANT_PROBE_TOO_SLOW,  /* it cannot keep up: the test would fall behind and fault */
} plant_probe_verdict_t;

/* The median step as a share of the budget: over TIGHT it is tight, over
 * REFUSE too slow. Without SCHED_FIFO every runnable process on the machine
 * may take the plant's core for a scheduler slice (measured: steps of up to
 * 115 ms on a loaded 2-core host), and the backlog of such a stall drains
 * only at the rate the step leaves free, so the plant is never better than
 * tight and too slow from half the budget on (a 56 % plant stalled, 330 ticks
 * behind; with SCHED_FIFO an 81 % one completed, 23 ticks behind at worst). */
#define PLANT_PROBE_TIGHT_PCT 50U
#define PLANT_PROBE_REFUSE_PCT 90U        /* with SCHED_FIFO */
#define PLANT_PROBE_REFUSE_PCT_OTHER 50U  /* on the ordinary scheduler */
#define PLANT_PROBE_STEPS 200U      /* steps timed (0.2 s of machine time) ... */
#define PLANT_PROBE_MAX_NS 2000000000LL /* ... or fewer, when they take longer than 2 s */

typedef struct {
    uint32_t steps;
    paced_summary_t wall;   /* per step, on CLOCK_MONOTONIC */
    paced_summary_t cpu;    /* per step, on the thread's CPU clock */
    int64_t budget_us;
    bool fifo;              /* the plant runs SCHED_FIFO (an input of the verdict) */
    plant_probe_verdict_t verdict;
    bool shared;            /* wall clearly over CPU: other work took the processor */
} plant_probe_t;

/* The verdict from the step times (pure: no clock). */
void plant_probe_judge(plant_probe_t *p);
/* Step p (a throwaway plant) up to PLANT_PROBE_STEPS ticks at velocity_m_per_s,
 * timing each, and judge against budget_ns (fifo: the plant has SCHED_FIFO). */
void plant_probe_run(plant_probe_t *out, plant_t *p, double velocity_m_per_s, int64_t budget_ns, bool fifo);
const char *plant_probe_verdict_name(plant_probe_verdict_t v);

#endif /* PLANT_TIMING_H */

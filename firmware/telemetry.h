/* telemetry.h - what the controller tells the bus each tick: SYNC, samples, STATUS, results.
 *
 *  - SYNC every tick, counter 1..PROTO_SYNC_COUNTER_MAX (CiA 301);
 *  - every TELEMETRY_PERIOD_MS ticks one sample: TELEM_FORCE (tared unfiltered
 *    force, tick mod 65536, sample counter mod 256, state) and directly after it
 *    TELEM_MOTION (position, extension) of the same sample;
 *  - STATUS whenever state, flags or fault code change, and every
 *    TELE_STATUS_TICKS otherwise;
 *  - the RESULT set, every index 0..PROTO_RES_COUNT-1 with the set's total and
 *    sequence number, one frame per tick (so that a set never adds more than one
 *    frame to a tick's bus load), started by tele_results_begin().
 * The module only builds frames; the controller sends them. */
#ifndef TELEMETRY_H
#define TELEMETRY_H

#include <stdbool.h>          /* bool */
#include <stdint.h>           /* int32_t, uint8_t, uint32_t */
#include "proto/can_frame.h"  /* struct can_frame */
#include "analysis.h"         /* analysis_result_t */
#include "proto/proto.h"      /* proto_status_t */

#define TELE_STATUS_TICKS 100 /* STATUS at least this often */

typedef struct {
    uint32_t period_ticks; /* TELEMETRY_PERIOD_MS, >= 1 */
} tele_cfg_t;

typedef struct {
    int32_t force_mN;
    int32_t position_nm;
    int32_t extension_nm;
    uint8_t state;
} tele_sample_t;

typedef struct {
    tele_cfg_t cfg;
    uint8_t sync_counter;     /* the last SYNC's counter */
    uint8_t sample_seq;       /* the next sample's counter */
    uint32_t next_sample_tick;
    uint32_t next_status_tick;
    proto_status_t last_status;
    bool status_sent;         /* a STATUS has gone out since init */
    uint8_t result_next;      /* next RESULT index to send; PROTO_RES_COUNT: none */
    uint8_t result_set_seq;
    uint32_t samples_sent;
    uint32_t sets_sent;
} tele_t;

void tele_init(tele_t *t, const tele_cfg_t *cfg, uint32_t now);
void tele_configure(tele_t *t, const tele_cfg_t *cfg);
void tele_sync(tele_t *t, struct can_frame *f);
/* True when a sample is due now: *force and *motion are the two frames, in that order. */
bool tele_sample(tele_t *t, uint32_t now, const tele_sample_t *s, struct can_frame *force,
                 struct can_frame *motion);
/* True when *f is a STATUS to send now. */
bool tele_status(tele_t *t, uint32_t now, const proto_status_t *st, struct can_frame *f);
/* Queue a result set (restarts one in progress). */
void tele_results_begin(tele_t *t, uint8_t set_seq);
/* True when *f is the next RESULT frame of the queued set. */
bool tele_results_next(tele_t *t, const analysis_result_t res[PROTO_RES_COUNT], struct can_frame *f);

#endif /* TELEMETRY_H */

/* console.h - the operator's node on the bus (node 3): configure, start, record.
 *
 * It is what a testing machine's PC software does, over CAN only: wait for the
 * controller's heartbeat, download every controller parameter by expedited SDO
 * (a refusal stops the run with the abort code), send START once STATUS says
 * the controller sees the plant (PEER_OK; a refused START stops the run with
 * the reason the controller's EMCY gives), follow STATUS,
 * turn telemetry pairs into samples, collect the RESULT set and the EMCYs, and
 * count what it lost (telemetry sequence gaps, malformed frames). It never
 * blocks: console_process() drains the port and returns, so the same node runs
 * in lockstep (`tensile run`) and as its own process (`tensile console`), with
 * the same behaviour: only how long it waits differs. Time is the SYNC count
 * it has seen. */
#ifndef CONSOLE_H
#define CONSOLE_H

#include <stdbool.h>               /* bool */
#include <stdint.h>                /* uint32_t */
#include "firmware/params.h"       /* PARAM_COUNT */
#include "proto/proto.h"           /* proto_result_t, proto_emcy_t */
#include "hal/can_port.h"          /* can_port_t */

typedef struct {
    double time_s; /* controller time since START */
    double position_mm;
    double extension_mm;
    double force_n;
    uint8_t state;
} console_sample_t;

typedef struct {
    void (*sample)(void *ctx, const console_sample_t *s);
    void (*emcy)(void *ctx, uint8_t node, const proto_emcy_t *e);
    void *ctx;
} console_events_t;

typedef enum {
    CONSOLE_WAIT_BOOT,   /* waiting for the controller's heartbeat */
    CONSOLE_CONFIGURE,   /* SDO downloads */
    CONSOLE_START,       /* START sent, waiting for the controller to leave IDLE */
    CONSOLE_RUNNING,
    CONSOLE_DONE,        /* back in IDLE with a complete result set */
    CONSOLE_FAILED,      /* a fault, a refusal or a timeout; see console.error */
} console_phase_t;

typedef struct {
    uint32_t frames;
    uint32_t malformed;      /* frames of a known id that did not decode */
    uint32_t telemetry_lost; /* samples missing by the sequence counter */
    uint32_t motion_lost;    /* TELEM_FORCE without its TELEM_MOTION */
    uint32_t samples;
    uint32_t emcys;
    uint32_t refusals;       /* EMCYs of refused commands (any node's commands) */
    uint32_t controller_resets; /* boot-up heartbeats after the first */
    uint32_t sdo_retries;    /* SDO requests sent again (no answer in SDO_RETRY_SYNCS) */
} console_stats_t;

typedef struct {
    can_port_t *port;
    const int32_t *fw_values; /* what to download, PARAM_COUNT values */
    console_events_t events;
    console_phase_t phase;
    uint32_t syncs;           /* the console's clock */
    uint32_t phase_since;     /* syncs at the last phase change */
    uint32_t plant_wait_syncs; /* how long START waits for the controller to see its plant */
    uint32_t heartbeat_syncs; /* heartbeat period; 0 = none */
    bool booted;              /* boot-up heartbeat sent */
    bool muted;               /* fault injection: nothing leaves the console */
    uint32_t next_param;
    bool sdo_pending;
    uint32_t sdo_sent_at;     /* syncs when the pending request last went out */
    bool start_sent;
    uint32_t start_retries;   /* STARTs sent again after refused_moving */
    uint32_t start_not_before; /* syncs: the next START not before this */
    /* controller state as last reported */
    proto_status_t status;
    bool have_status;
    bool left_idle;
    bool idle_seen;           /* back in IDLE after the test ... */
    uint32_t idle_since;      /* ... since this sync (or the last request for the results) */
    uint32_t results_requests; /* PROTO_CMD_RESULTS sent for a set a lost frame left incomplete */
    uint32_t start_tick;      /* controller tick when the test left IDLE */
    /* telemetry pairing */
    bool force_pending;
    proto_telem_force_t pending;
    bool have_seq;
    uint8_t last_seq;
    uint16_t last_time_ms;
    /* results */
    proto_result_t results[PROTO_RES_COUNT];
    bool have_result[PROTO_RES_COUNT];
    uint8_t result_total;
    bool results_complete;
    /* faults, and commands the controller refused (its EMCY PROTO_EMCY_REFUSED) */
    uint16_t fault_code;     /* the last fault's EMCY code; a refusal is none */
    proto_emcy_t fault_emcy; /* that fault's EMCY */
    proto_emcy_t last_emcy;  /* the last EMCY of all */
    proto_emcy_t last_refusal;
    console_stats_t stats;
    char error[256];
} console_t;

void console_init(console_t *c, can_port_t *port, const int32_t fw_values[PARAM_COUNT],
                  const console_events_t *events);
void console_process(console_t *c);
/* How long, in syncs (ms at the controller's 1 kHz tick), the console waits
 * after configuring for STATUS to report the plant alive (PEER_OK) before it
 * gives up; START goes out the moment it does. 2 000 unless set: in lockstep
 * the plant is there from the first tick, a plant process may come later. */
void console_set_plant_wait(console_t *c, uint32_t syncs);
/* The console's heartbeat (node PROTO_NODE_HOST): boot-up at its first
 * process, then every period_syncs SYNCs; 0 (the default) sends none. The
 * controller stops a running machine when it stops (host_timeout_ms). */
void console_set_heartbeat(console_t *c, uint32_t period_syncs);
/* Fault injection: a muted console sends nothing (its heartbeat and commands
 * stop, as when its process hangs) and still records what it hears. */
void console_set_muted(console_t *c, bool muted);
/* DONE or FAILED. */
bool console_finished(const console_t *c);
/* Ask the controller to stop the crosshead now (operator stop). */
void console_stop(console_t *c);
/* The operator's stop of a whole test (a signal, a closed terminal): STOP to
 * the controller, and the test ends FAILED with why (for the report). The
 * console goes on recording, so the stop itself is in the files. */
void console_abort(console_t *c, const char *why);

#endif /* CONSOLE_H */

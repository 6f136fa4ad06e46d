/* controller.h - the firmware's entry points: ctl_init() once, ctl_tick() at 1 kHz.
 *
 * The controller owns every module's state (one static struct) and is the only
 * code that calls the HAL. Order inside one tick (ctl_tick):
 *   1. time and sample: hal_ticks(), hal_sample_read(); acquire converts it
 *      (force, tare, filter, position, extension);
 *   2. input safety: E-stop, drive fault, overload, ADC rail, lost sensor
 *      samples, lost plant heartbeat (hal_peer_silence_ticks()); a new cause
 *      shuts down at once (ctl_shutdown: FAULT, motor off, one EMCY per cause);
 *   3. bus in: at most CTL_RX_PER_TICK frames from hal_can_receive(): NMT, SDO,
 *      host commands (the sequence accepts or refuses them), malformed or
 *      unknown frames counted and dropped;
 *   4. analysis hook (PULL, fresh sample), then the sequence's own conditions
 *      (tare done, preload reached, break, return settled); a state entered
 *      runs its entry action (drive off, tare, zero extension, results, ...);
 *   5. motion: reference and position loop -> velocity;
 *   6. motion safety: travel limit (moving into a switch or soft limit), stall
 *      (following error); a new cause shuts down before the drive sees it;
 *   7. drive: hal_drive_write(), exactly once per tick, (0, false) unless a
 *      motion runs and no fault is present;
 *   8. SYNC (the plant steps its physics on it);
 *   9. telemetry sample, one RESULT frame while a set is queued, STATUS, heartbeat;
 *  10. the read-only view (ctl_view) is brought up to date.
 * So a fault seen in a sample is acted on in the tick that reads the sample, and
 * the drive command of that tick is already (0, false).
 *
 * Parameters: param_reset() at init (defaults); afterwards they change only
 * through the SDO server, and every accepted download reconfigures the modules. */
#ifndef CONTROLLER_H
#define CONTROLLER_H

#include <stdbool.h>     /* bool */
#include <stdint.h>      /* int32_t, uint8_t, uint16_t, uint32_t */
#include "analysis.h"    /* analysis_result_t */
#include "proto/proto.h" /* PROTO_RES_COUNT */

#define CTL_RX_PER_TICK 16         /* bus frames handled per tick; the rest wait in the HAL */
#define CTL_PROTOCOL_QUIET_TICKS 100 /* a new protocol-error burst after this much quiet */

/* What the controller is doing, for tests and the host's ground-truth checks.
 * Brought up to date at the end of every ctl_tick() (and by ctl_init()). */
typedef struct {
    uint32_t tick;              /* hal_ticks() of the last tick */
    uint8_t state;              /* proto_state_t */
    uint8_t nmt_state;          /* proto_hb_state_t */
    uint8_t flags;              /* PROTO_FLAG_*, as in STATUS */
    uint16_t fault_code;        /* the active fault's EMCY code, 0 when none */
    int32_t fault_value;        /* what tripped it */
    uint16_t fault_causes;      /* SAFETY_BIT mask of the causes present now */
    /* measurements */
    int32_t force_mN;           /* tared, unfiltered (the telemetry force) */
    int32_t force_filt_mN;      /* tared, filtered (peak and break) */
    int32_t force_cal_mN;       /* calibrated, untared (overload) */
    int32_t tare_mN;
    int32_t position_nm;
    int32_t extension_nm;
    /* motion */
    int32_t reference_nm;       /* where the crosshead should be */
    int32_t following_error_nm;
    int32_t drive_velocity_nm_per_s; /* the last hal_drive_write() */
    bool drive_enable;
    int32_t start_position_nm;  /* the return target (crosshead at START) */
    /* the test */
    uint32_t tests;             /* STARTs accepted */
    uint32_t preload_end_tick;  /* start of the test clock */
    bool results_final;
    uint8_t result_set_seq;
    analysis_result_t results[PROTO_RES_COUNT];
    /* counters */
    uint32_t commands;          /* host commands received */
    uint32_t commands_refused;
    uint32_t commands_foreign;  /* refused: from a node other than HOST_NODE_ID (Source) */
    uint8_t last_refusal;       /* proto_refusal_t of the last refused command (its EMCY's reason) */
    uint32_t frames_rx;
    uint32_t frames_malformed;  /* addressed to the controller, undecodable */
    uint32_t frames_unknown;    /* addressed to the controller, no such object */
    uint32_t frames_foreign;    /* for other nodes: ignored */
    uint32_t emcy_sent;
    uint32_t host_heartbeats;   /* the console's heartbeats received (CiA 301 consumer) */
    uint32_t tx_failed;         /* hal_can_send() refused a frame */
    uint32_t samples;           /* fresh sensor samples */
    uint32_t sample_seq_gaps;   /* sensor samples missed (4-bit counter) */
    uint32_t sdo_downloads, sdo_uploads, sdo_aborts;
    uint32_t last_sdo_abort;
} ctl_view_t;

/* Once, after the HAL is ready (hal_sim_attach() in the simulator): hal_init(),
 * param_reset(), every module, the boot-up heartbeat. */
void ctl_init(void);
/* One 1 kHz tick (see the order above). */
void ctl_tick(void);
/* The view; valid until the next ctl_tick()/ctl_init(). Never NULL. */
const ctl_view_t *ctl_view(void);

#endif /* CONTROLLER_H */

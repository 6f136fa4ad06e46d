/* sequence.h - the test sequence: which state the machine is in, and why it changes.
 *
 *   INIT -> IDLE
 *   IDLE  --START-->  TARE (drive off, tare averaged) -> PRELOAD (test speed until
 *         the filtered force reaches PRELOAD_MN: extension and test clock zeroed)
 *         -> PULL (break detection armed above BREAK_ACTIVATION_MN) --break-->
 *         BROKEN (crosshead stopped, results final) -> RETURN (to the position of
 *         START) -> IDLE
 *   IDLE  --TARE--> TARE -> IDLE;   IDLE --JOG v--> JOG --JOG 0--> IDLE
 *   IDLE, HOLD --RETURN--> RETURN -> IDLE
 *   any moving or testing state --STOP--> HOLD;  HOLD --STOP--> IDLE (ends the hold)
 *   any --fault--> FAULT --CLEAR_FAULT, no cause left--> IDLE
 *
 * A break is a filtered force below BREAK_THRESHOLD_PCT of the peak (method
 * BREAK_DROP) or a fall of more than BREAK_SHARP_PCT of the peak between two
 * filtered readings (BREAK_SHARP); with the 8-sample average a fracture shows
 * as a fall of 1/8 of the force per reading, so the default 5 % catches a sudden
 * drop of 40 % or more at the first reading after it, while the filtered
 * noise (~3.5 mN per reading) is far below 5 % of any armed peak.
 *
 * The module decides and the controller acts: every call returns the state it
 * left the machine in and whether that state was just entered; the controller
 * runs the entry actions (drive, tare, zero, results). A command that does not
 * fit the state, or whose preconditions fail, is refused whole and counted,
 * with the reason (the verdict) that the controller sends on the bus. */
#ifndef SEQUENCE_H
#define SEQUENCE_H

#include <stdbool.h>      /* bool */
#include <stdint.h>       /* int32_t, uint8_t, uint32_t */
#include "proto/proto.h"  /* PROTO_REFUSED_*: the reasons on the bus */

#define SEQ_BROKEN_DWELL_TICKS 100 /* stand still after a break before returning */

typedef struct {
    int32_t preload_mN;
    int32_t break_activation_mN;
    int32_t break_threshold_pct;
    int32_t break_sharp_pct;
    int32_t max_velocity_nm_per_s; /* fastest jog accepted */
} seq_cfg_t;

typedef struct {
    bool fresh;               /* a new sample this tick */
    int32_t force_filt_mN;    /* tared, filtered */
    int32_t position_nm;
    bool tare_done;
    bool motion_done;         /* RETURN has settled */
    bool peer_ok;             /* plant alive and sampling */
    bool ready;               /* calibration usable */
    uint8_t limits;           /* SAFETY_LIMIT_* */
    bool fault_clearable;     /* no fault cause present */
    bool can_move;            /* NMT operational */
    bool method_conflict;     /* the test method's parameters contradict each other */
    bool at_rest;             /* the crosshead has stood still for a while (a tare reads a still load) */
} seq_in_t;

/* A refusal is the reason the controller sends on the bus (proto_refusal_t,
 * EMCY PROTO_EMCY_REFUSED(verdict)). */
typedef enum {
    SEQ_ACCEPTED = 0,
    SEQ_REFUSED_STATE = PROTO_REFUSED_STATE,             /* the command does not fit the state */
    SEQ_REFUSED_NO_PLANT = PROTO_REFUSED_NO_PLANT,       /* the plant is not alive (peer_ok) */
    SEQ_REFUSED_CALIBRATION = PROTO_REFUSED_CALIBRATION, /* calibration unusable (ready) */
    SEQ_REFUSED_NOT_OPERATIONAL = PROTO_REFUSED_NOT_OPERATIONAL, /* NMT not operational (can_move) */
    SEQ_REFUSED_LIMIT = PROTO_REFUSED_LIMIT,             /* the motion would go into an active limit */
    SEQ_REFUSED_VALUE = PROTO_REFUSED_VALUE,             /* argument out of range (jog speed) */
    SEQ_REFUSED_CLEAR = PROTO_REFUSED_FAULT_PRESENT,     /* clear while a fault cause is still present */
    SEQ_REFUSED_METHOD = PROTO_REFUSED_METHOD,           /* START with crossed test-method windows */
    SEQ_REFUSED_MOVING = PROTO_REFUSED_MOVING,           /* TARE or START with the crosshead not at rest */
} seq_verdict_t;

typedef struct {
    uint8_t state;       /* proto_state_t after the call */
    bool entered;        /* that state was entered by this call */
    uint8_t verdict;     /* seq_verdict_t (commands) */
    uint8_t break_method;/* PROTO_METHOD_BREAK_*: this tick saw the break */
} seq_event_t;

typedef struct {
    seq_cfg_t cfg;
    uint8_t state;         /* proto_state_t */
    bool tare_only;        /* TARE came from the TARE command, not START */
    bool armed;            /* break detection armed */
    bool broken;           /* the last test ended with a break */
    bool has_start;        /* start_position_nm is meaningful */
    int32_t start_position_nm; /* crosshead at START: the return target */
    int32_t jog_nm_per_s;
    int32_t peak_mN;       /* filtered, since the preload ended */
    int32_t last_force_mN; /* previous filtered reading */
    uint32_t dwell_ticks;
    uint32_t tests;        /* STARTs accepted */
    uint32_t refused;      /* commands refused */
} seq_t;

void seq_init(seq_t *s, const seq_cfg_t *cfg);
void seq_configure(seq_t *s, const seq_cfg_t *cfg);
/* INIT -> IDLE (the controller's first tick). */
seq_event_t seq_start(seq_t *s);
/* A host command (proto_cmd_t) with its argument. */
seq_event_t seq_command(seq_t *s, uint8_t cmd, int32_t arg, const seq_in_t *in);
/* The conditions of the state in force. */
seq_event_t seq_tick(seq_t *s, const seq_in_t *in);
/* Any fault: FAULT now. */
seq_event_t seq_fault(seq_t *s);
/* True outside IDLE (parameters that want an idle machine refuse then). */
bool seq_busy(const seq_t *s);

#endif /* SEQUENCE_H */

/* sequence.c - the test sequence state machine (see sequence.h). */
#include "sequence.h"
#include "fixed.h"       /* fx_abs_sat */
#include "proto/proto.h" /* PROTO_STATE_*, PROTO_CMD_*, PROTO_METHOD_* */
#include "safety.h"      /* SAFETY_LIMIT_* */

void seq_init(seq_t *s, const seq_cfg_t *cfg)
{
    *s = (seq_t){ 0 };
    s->cfg = *cfg;
    s->state = PROTO_STATE_INIT;
}

void seq_configure(seq_t *s, const seq_cfg_t *cfg)
{
    s->cfg = *cfg;
}

static seq_event_t stay(const seq_t *s)
{
    return (seq_event_t){ .state = s->state, .entered = false, .verdict = SEQ_ACCEPTED };
}

static seq_event_t enter(seq_t *s, uint8_t state)
{
    s->state = state;
    s->dwell_ticks = 0;
    return (seq_event_t){ .state = state, .entered = true, .verdict = SEQ_ACCEPTED };
}

static seq_event_t refuse(seq_t *s, seq_verdict_t why)
{
    s->refused++;
    seq_event_t ev = stay(s);
    ev.verdict = (uint8_t)why;
    return ev;
}

seq_event_t seq_start(seq_t *s)
{
    return s->state == PROTO_STATE_INIT ? enter(s, PROTO_STATE_IDLE) : stay(s);
}

seq_event_t seq_fault(seq_t *s)
{
    s->armed = false;
    return s->state == PROTO_STATE_FAULT ? stay(s) : enter(s, PROTO_STATE_FAULT);
}

bool seq_busy(const seq_t *s)
{
    return s->state != PROTO_STATE_IDLE;
}

/* Would a motion in direction dir (+1 up) go into an active limit? */
static bool into_limit(const seq_in_t *in, int32_t dir)
{
    return (dir > 0 && (in->limits & SAFETY_LIMIT_UPPER)) || (dir < 0 && (in->limits & SAFETY_LIMIT_LOWER));
}

static bool moving_state(uint8_t st)
{
    switch (st) {
    case PROTO_STATE_TARE: case PROTO_STATE_PRELOAD: case PROTO_STATE_PULL:
    case PROTO_STATE_BROKEN: case PROTO_STATE_RETURN: case PROTO_STATE_JOG:
        return true;
    default:
        return false;
    }
}

/* What a motion needs: NMT operational, the plant alive; the calibration too
 * where the force counts. SEQ_ACCEPTED, or the first that is missing. */
static seq_verdict_t not_ready(const seq_in_t *in, bool need_calibration)
{
    if (!in->can_move)
        return SEQ_REFUSED_NOT_OPERATIONAL;
    if (!in->peer_ok)
        return SEQ_REFUSED_NO_PLANT;
    if (need_calibration && !in->ready)
        return SEQ_REFUSED_CALIBRATION;
    return SEQ_ACCEPTED;
}

static seq_event_t cmd_start(seq_t *s, const seq_in_t *in)
{
    if (s->state != PROTO_STATE_IDLE)
        return refuse(s, SEQ_REFUSED_STATE);
    seq_verdict_t why = not_ready(in, true);
    if (why != SEQ_ACCEPTED)
        return refuse(s, why);
    if (into_limit(in, +1))
        return refuse(s, SEQ_REFUSED_LIMIT);
    if (in->method_conflict)
        return refuse(s, SEQ_REFUSED_METHOD);
    if (!in->at_rest) /* its tare must read a still load */
        return refuse(s, SEQ_REFUSED_MOVING);
    s->tare_only = false;
    s->armed = false;
    s->broken = false;
    s->has_start = true;
    s->start_position_nm = in->position_nm;
    s->peak_mN = 0;
    s->tests++;
    return enter(s, PROTO_STATE_TARE);
}

static seq_event_t cmd_stop(seq_t *s)
{
    if (moving_state(s->state)) {
        s->armed = false;
        return enter(s, PROTO_STATE_HOLD);
    }
    if (s->state == PROTO_STATE_HOLD)
        return enter(s, PROTO_STATE_IDLE);
    return stay(s); /* already still: nothing to stop, nothing refused */
}

static seq_event_t cmd_return(seq_t *s, const seq_in_t *in)
{
    if (s->state != PROTO_STATE_IDLE && s->state != PROTO_STATE_HOLD)
        return refuse(s, SEQ_REFUSED_STATE);
    if (!s->has_start)
        return refuse(s, SEQ_REFUSED_STATE);
    seq_verdict_t why = not_ready(in, false);
    if (why != SEQ_ACCEPTED)
        return refuse(s, why);
    int32_t dir = s->start_position_nm > in->position_nm ? 1 : (s->start_position_nm < in->position_nm ? -1 : 0);
    if (into_limit(in, dir))
        return refuse(s, SEQ_REFUSED_LIMIT);
    return enter(s, PROTO_STATE_RETURN);
}

static seq_event_t cmd_tare(seq_t *s, const seq_in_t *in)
{
    if (s->state != PROTO_STATE_IDLE)
        return refuse(s, SEQ_REFUSED_STATE);
    if (!in->peer_ok) /* the drive stays off: NMT operational is not needed */
        return refuse(s, SEQ_REFUSED_NO_PLANT);
    if (!in->ready)
        return refuse(s, SEQ_REFUSED_CALIBRATION);
    if (!in->at_rest) /* a coasting crosshead pulls on the load cell */
        return refuse(s, SEQ_REFUSED_MOVING);
    s->tare_only = true;
    return enter(s, PROTO_STATE_TARE);
}

/* A jog refused while jogging also ends the jog: the operator asked for
 * another motion, and keeping the old one is neither what was asked nor
 * still. The drive stops as for JOG 0; the refusal says why. */
static seq_event_t refuse_jog(seq_t *s, seq_verdict_t why)
{
    if (s->state != PROTO_STATE_JOG)
        return refuse(s, why);
    s->refused++;
    seq_event_t ev = enter(s, PROTO_STATE_IDLE);
    ev.verdict = (uint8_t)why;
    return ev;
}

static seq_event_t cmd_jog(seq_t *s, int32_t v, const seq_in_t *in)
{
    if (s->state != PROTO_STATE_IDLE && s->state != PROTO_STATE_JOG)
        return refuse(s, SEQ_REFUSED_STATE);
    if (v == 0)
        return s->state == PROTO_STATE_JOG ? enter(s, PROTO_STATE_IDLE) : stay(s);
    if (fx_abs_sat(v) > s->cfg.max_velocity_nm_per_s)
        return refuse_jog(s, SEQ_REFUSED_VALUE);
    seq_verdict_t why = not_ready(in, false);
    if (why != SEQ_ACCEPTED)
        return refuse_jog(s, why);
    if (into_limit(in, v > 0 ? 1 : -1))
        return refuse_jog(s, SEQ_REFUSED_LIMIT);
    s->jog_nm_per_s = v;
    /* a new speed while jogging is a fresh entry: the controller re-commands */
    return enter(s, PROTO_STATE_JOG);
}

static seq_event_t cmd_clear(seq_t *s, const seq_in_t *in)
{
    if (s->state != PROTO_STATE_FAULT)
        return refuse(s, SEQ_REFUSED_STATE);
    if (!in->fault_clearable)
        return refuse(s, SEQ_REFUSED_CLEAR);
    return enter(s, PROTO_STATE_IDLE);
}

seq_event_t seq_command(seq_t *s, uint8_t cmd, int32_t arg, const seq_in_t *in)
{
    if (s->state == PROTO_STATE_FAULT && cmd != PROTO_CMD_CLEAR_FAULT && cmd != PROTO_CMD_STOP
        && cmd != PROTO_CMD_RESULTS)
        return refuse(s, SEQ_REFUSED_STATE);
    switch (cmd) {
    case PROTO_CMD_START: return cmd_start(s, in);
    case PROTO_CMD_STOP: return cmd_stop(s);
    case PROTO_CMD_RETURN: return cmd_return(s, in);
    case PROTO_CMD_TARE: return cmd_tare(s, in);
    case PROTO_CMD_JOG: return cmd_jog(s, arg, in);
    case PROTO_CMD_CLEAR_FAULT: return cmd_clear(s, in);
    case PROTO_CMD_RESULTS: return stay(s); /* the controller resends; no state change */
    default: return refuse(s, SEQ_REFUSED_STATE);
    }
}

/* PULL: armed once past the activation force; then a drop below the threshold
 * share of the peak, or a sharp fall between two readings, is the break.
 * peak * pct fits int64 for any int32 peak. */
static uint8_t break_check(seq_t *s, int32_t f_mN)
{
    if (f_mN > s->peak_mN)
        s->peak_mN = f_mN;
    if (!s->armed && f_mN > s->cfg.break_activation_mN)
        s->armed = true;
    uint8_t method = PROTO_METHOD_NONE;
    if (s->armed) {
        int64_t peak = s->peak_mN;
        if ((int64_t)f_mN * 100 < peak * s->cfg.break_threshold_pct)
            method = PROTO_METHOD_BREAK_DROP;
        else if (((int64_t)s->last_force_mN - f_mN) * 100 > peak * s->cfg.break_sharp_pct)
            method = PROTO_METHOD_BREAK_SHARP;
    }
    s->last_force_mN = f_mN;
    return method;
}

seq_event_t seq_tick(seq_t *s, const seq_in_t *in)
{
    switch (s->state) {
    case PROTO_STATE_INIT:
        return seq_start(s);
    case PROTO_STATE_TARE:
        if (in->tare_done)
            return enter(s, s->tare_only ? PROTO_STATE_IDLE : PROTO_STATE_PRELOAD);
        break;
    case PROTO_STATE_PRELOAD:
        if (in->fresh && in->force_filt_mN >= s->cfg.preload_mN) {
            s->peak_mN = in->force_filt_mN;
            s->last_force_mN = in->force_filt_mN;
            return enter(s, PROTO_STATE_PULL);
        }
        break;
    case PROTO_STATE_PULL:
        if (in->fresh) {
            uint8_t method = break_check(s, in->force_filt_mN);
            if (method != PROTO_METHOD_NONE) {
                s->armed = false;
                s->broken = true;
                seq_event_t ev = enter(s, PROTO_STATE_BROKEN);
                ev.break_method = method;
                return ev;
            }
        }
        break;
    case PROTO_STATE_BROKEN:
        if (++s->dwell_ticks >= SEQ_BROKEN_DWELL_TICKS)
            return enter(s, PROTO_STATE_RETURN);
        break;
    case PROTO_STATE_RETURN:
        if (in->motion_done)
            return enter(s, PROTO_STATE_IDLE);
        break;
    default:
        break;
    }
    return stay(s);
}

/* safety.c - fault conditions and their bookkeeping (see safety.h). */
#include "safety.h"
#include "hal/hal.h"     /* HAL_IN_* */
#include "acquire.h"     /* ACQ_ADC_MIN, ACQ_ADC_MAX */
#include "proto/proto.h" /* PROTO_EMCY_*, PROTO_ERRREG_* */

void safety_init(safety_t *s, const safety_cfg_t *cfg)
{
    *s = (safety_t){ 0 };
    s->cfg = *cfg;
}

void safety_configure(safety_t *s, const safety_cfg_t *cfg)
{
    s->cfg = *cfg;
}

static void set_cause(safety_t *s, safety_cause_t c, bool present, int32_t value)
{
    if (present) {
        if (!(s->active & SAFETY_BIT(c)))
            s->value[c] = value; /* the value at the moment it tripped */
        s->active |= SAFETY_BIT(c);
    } else {
        s->active &= (uint16_t)~SAFETY_BIT(c);
    }
}

static uint16_t take_new(safety_t *s, uint16_t owned)
{
    uint16_t fresh = s->active & owned & (uint16_t)~s->reported;
    s->reported |= fresh;
    return fresh;
}

static int32_t ticks_value(uint32_t ticks)
{
    return ticks > INT32_MAX ? INT32_MAX : (int32_t)ticks;
}

uint16_t safety_check_inputs(safety_t *s, const safety_in_t *in)
{
    const safety_cfg_t *c = &s->cfg;
    int32_t f = in->force_cal_mN;
    bool over = f > c->overload_mN || f < -c->overload_mN;
    bool rail = in->adc_counts >= ACQ_ADC_MAX || in->adc_counts <= ACQ_ADC_MIN;
    bool heard = in->peer_silence_ticks != UINT32_MAX;
    bool hb_lost = heard && in->peer_silence_ticks > c->heartbeat_timeout_ticks;
    bool sensor_lost = in->sensor_seen && in->sensor_stale_ticks >= c->sensor_timeout_ticks;
    /* The console may come and go while the machine stands; while it works,
     * nobody would see or record it without the console. */
    bool host_lost = in->host_needed && in->host_silence_ticks != UINT32_MAX &&
                     in->host_silence_ticks > c->host_timeout_ticks;
    /* A sample whose position moved further than the top speed allows is no
     * encoder reading (a corrupted frame, a counter that skipped). */
    int64_t step_max = (int64_t)c->encoder_step_max_nm * (in->position_step_ticks ? in->position_step_ticks : 1U);
    int64_t step = in->position_step_nm;
    bool encoder = step > step_max || step < -step_max;

    set_cause(s, SAFETY_ESTOP, in->inputs & HAL_IN_ESTOP, in->inputs);
    set_cause(s, SAFETY_DRIVE_FAULT, in->inputs & HAL_IN_DRIVE_FAULT, in->inputs);
    set_cause(s, SAFETY_BUS_OFF, in->bus_off, 0);
    set_cause(s, SAFETY_SENSOR_RANGE, rail, in->adc_counts);
    set_cause(s, SAFETY_OVERLOAD, over, f);
    set_cause(s, SAFETY_ENCODER, encoder, in->position_step_nm);
    set_cause(s, SAFETY_SENSOR_LOST, sensor_lost, ticks_value(in->sensor_stale_ticks));
    set_cause(s, SAFETY_HEARTBEAT, hb_lost, ticks_value(in->peer_silence_ticks));
    set_cause(s, SAFETY_HOST_LOST, host_lost, ticks_value(in->host_silence_ticks));
    s->peer_ok = heard && !hb_lost && in->sensor_seen && !sensor_lost;

    uint8_t lim = 0;
    if ((in->inputs & HAL_IN_LIMIT_LOWER) || in->position_nm <= c->travel_min_nm)
        lim |= SAFETY_LIMIT_LOWER;
    if ((in->inputs & HAL_IN_LIMIT_UPPER) || in->position_nm >= c->travel_max_nm)
        lim |= SAFETY_LIMIT_UPPER;
    if (in->inputs & (HAL_IN_LIMIT_LOWER | HAL_IN_LIMIT_UPPER))
        lim |= SAFETY_LIMIT_SWITCH;
    s->limits = lim;
    s->position_nm = in->position_nm;
    return take_new(s, (uint16_t)~SAFETY_MOTION_CAUSES);
}

uint16_t safety_check_motion(safety_t *s, const safety_motion_t *mo)
{
    bool down = mo->enable && mo->velocity_nm_per_s < 0;
    bool up = mo->enable && mo->velocity_nm_per_s > 0;
    bool into_limit = (down && (s->limits & SAFETY_LIMIT_LOWER)) || (up && (s->limits & SAFETY_LIMIT_UPPER));
    int32_t e = mo->following_error_nm;
    bool stall = mo->enable && (e > s->cfg.stall_error_nm || e < -s->cfg.stall_error_nm);
    set_cause(s, SAFETY_TRAVEL_LIMIT, into_limit, s->position_nm);
    set_cause(s, SAFETY_STALL, stall, e);
    return take_new(s, SAFETY_MOTION_CAUSES);
}

bool safety_clearable(const safety_t *s)
{
    return s->active == 0;
}

void safety_acknowledge(safety_t *s)
{
    s->reported = 0;
}

uint8_t safety_limits(const safety_t *s)
{
    return s->limits;
}

safety_cause_t safety_first(uint16_t mask)
{
    for (uint32_t c = 0; c < SAFETY_CAUSE_COUNT; c++)
        if (mask & SAFETY_BIT(c))
            return (safety_cause_t)c;
    return SAFETY_CAUSE_COUNT;
}

uint16_t safety_emcy_code(safety_cause_t cause)
{
    static const uint16_t codes[SAFETY_CAUSE_COUNT] = {
        [SAFETY_ESTOP] = PROTO_EMCY_ESTOP,
        [SAFETY_DRIVE_FAULT] = PROTO_EMCY_DRIVE_FAULT,
        [SAFETY_BUS_OFF] = PROTO_EMCY_BUS_OFF,
        [SAFETY_SENSOR_RANGE] = PROTO_EMCY_SENSOR_RANGE,
        [SAFETY_OVERLOAD] = PROTO_EMCY_OVERLOAD,
        [SAFETY_ENCODER] = PROTO_EMCY_ENCODER,
        [SAFETY_SENSOR_LOST] = PROTO_EMCY_SENSOR_LOST,
        [SAFETY_HEARTBEAT] = PROTO_EMCY_HEARTBEAT,
        [SAFETY_HOST_LOST] = PROTO_EMCY_HOST_LOST,
        [SAFETY_TRAVEL_LIMIT] = PROTO_EMCY_TRAVEL_LIMIT,
        [SAFETY_STALL] = PROTO_EMCY_STALL,
    };
    return cause < SAFETY_CAUSE_COUNT ? codes[cause] : PROTO_EMCY_NO_ERROR;
}

/* CiA 301 error register: generic always; communication for lost peers. */
uint8_t safety_error_register(safety_cause_t cause)
{
    switch (cause) {
    case SAFETY_SENSOR_LOST:
    case SAFETY_HEARTBEAT:
    case SAFETY_HOST_LOST:
    case SAFETY_BUS_OFF:
        return PROTO_ERRREG_GENERIC | PROTO_ERRREG_COMMUNICATION;
    case SAFETY_OVERLOAD:
    case SAFETY_ESTOP:
        return PROTO_ERRREG_GENERIC | PROTO_ERRREG_MANUFACTURER;
    case SAFETY_CAUSE_COUNT:
        return 0;
    default:
        return PROTO_ERRREG_GENERIC;
    }
}

/* safety.h - the fault conditions: which are present, which are new, what tripped them.
 *
 * safety_check_inputs() looks at the sample and the plant's liveness before the
 * controller decides anything; safety_check_motion() looks at the motion the
 * controller has just decided (direction into a limit, following error) before
 * it reaches the drive. Both return the causes that have newly appeared and not
 * yet been reported in this fault episode: the controller shuts down on the first
 * and sends one EMCY per cause (controller.c, ctl_shutdown, the one path). A
 * fault clears only when none of its causes is present any more
 * (safety_clearable) and the host says so (PROTO_CMD_CLEAR_FAULT).
 *
 * Travel limits are directional: a limit (switch, or the soft limit
 * TRAVEL_MIN/MAX_NM) trips only while the drive moves towards it. With the motor
 * off after the trip the cause is gone, the fault can be cleared, and a jog away
 * from the limit is possible (a jog into it is refused by the sequence, which
 * sees safety_limits()). */
#ifndef SAFETY_H
#define SAFETY_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* int32_t, uint16_t, uint32_t */

typedef enum { /* in the order of precedence: the first present cause is the fault's code */
    SAFETY_ESTOP = 0,
    SAFETY_DRIVE_FAULT,
    SAFETY_BUS_OFF,        /* our CAN controller is off the bus: the drive is out of reach */
    SAFETY_SENSOR_RANGE,   /* before the overload: a railed ADC's force is no measurement */
    SAFETY_OVERLOAD,
    SAFETY_ENCODER,        /* the position jumped further than the drive can move */
    SAFETY_SENSOR_LOST,
    SAFETY_HEARTBEAT,
    SAFETY_HOST_LOST,      /* the console's heartbeat stopped while the machine works */
    SAFETY_TRAVEL_LIMIT,
    SAFETY_STALL,
    SAFETY_CAUSE_COUNT
} safety_cause_t;

#define SAFETY_BIT(cause) ((uint16_t)(1U << (cause)))
/* causes that safety_check_motion() owns; the others are the inputs' */
#define SAFETY_MOTION_CAUSES (SAFETY_BIT(SAFETY_TRAVEL_LIMIT) | SAFETY_BIT(SAFETY_STALL))

#define SAFETY_LIMIT_LOWER 0x01U /* at or past the lower limit (switch or soft) */
#define SAFETY_LIMIT_UPPER 0x02U
#define SAFETY_LIMIT_SWITCH 0x04U /* a limit switch is active */

typedef struct {
    int32_t overload_mN;           /* |calibrated force| above this trips */
    int32_t travel_min_nm, travel_max_nm;
    uint32_t heartbeat_timeout_ticks;
    uint32_t host_timeout_ticks;
    uint32_t sensor_timeout_ticks;
    int32_t stall_error_nm;
    int32_t encoder_step_max_nm; /* the most a sample may move per tick since the last */
} safety_cfg_t;

typedef struct {
    int32_t force_cal_mN;     /* calibrated, untared, unfiltered: what the cell carries */
    int32_t adc_counts;
    int32_t position_nm;
    uint8_t inputs;           /* HAL_IN_* */
    uint32_t peer_silence_ticks; /* UINT32_MAX: never heard */
    uint32_t host_silence_ticks; /* the console's heartbeat; UINT32_MAX: never heard */
    bool host_needed;         /* the machine works (a test or a motion): losing the host stops it */
    bool bus_off;             /* hal_can_bus_off() */
    bool sensor_seen;         /* a sample has ever arrived */
    uint32_t sensor_stale_ticks;
    int32_t position_step_nm; /* this tick's fresh sample against the one before (0 if none) */
    uint32_t position_step_ticks; /* ticks between the two samples (>= 1) */
} safety_in_t;

typedef struct {
    int32_t velocity_nm_per_s; /* the motion just decided */
    bool enable;
    int32_t following_error_nm;
} safety_motion_t;

typedef struct {
    safety_cfg_t cfg;
    uint16_t active;   /* causes present now (SAFETY_BIT) */
    uint16_t reported; /* causes already reported in this fault episode */
    uint8_t limits;    /* SAFETY_LIMIT_* */
    bool peer_ok;      /* plant heard and sampled within their timeouts */
    int32_t position_nm; /* of this tick's inputs, for a limit's EMCY */
    int32_t value[SAFETY_CAUSE_COUNT]; /* what tripped each cause, for its EMCY */
} safety_t;

void safety_init(safety_t *s, const safety_cfg_t *cfg);
void safety_configure(safety_t *s, const safety_cfg_t *cfg);
/* Returns the new causes (SAFETY_BIT mask). */
uint16_t safety_check_inputs(safety_t *s, const safety_in_t *in);
uint16_t safety_check_motion(safety_t *s, const safety_motion_t *mo);
/* No cause present. */
bool safety_clearable(const safety_t *s);
/* The fault was cleared: causes may be reported again. */
void safety_acknowledge(safety_t *s);
uint8_t safety_limits(const safety_t *s);
/* The first cause of a mask (SAFETY_CAUSE_COUNT if none) and its EMCY code. */
safety_cause_t safety_first(uint16_t mask);
uint16_t safety_emcy_code(safety_cause_t cause);
uint8_t safety_error_register(safety_cause_t cause);

#endif /* SAFETY_H */

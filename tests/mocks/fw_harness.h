/* fw_harness.h - runs the whole controller against the mocked HAL and a tiny plant in doubles.
 *
 * fw_boot() resets the mock and calls ctl_init(); fw_step() is one lockstep
 * tick: hal_mock.ticks++, the sample and the peer silence are queued for the
 * controller with will_return() (so a second hal_sample_read() or
 * hal_peer_silence_ticks() in one tick fails the test: each is read exactly once
 * per tick), ctl_tick(), then the plant takes the drive command and advances
 * exactly 1 ms, and its next sample is what the next tick reads.
 *
 * The plant is deliberately simple and independent of firmware code: a drive
 * with a first-order velocity lag that stops at once when disabled, the
 * default leadscrew and encoder (floor, like an incremental encoder), a linear
 * specimen that carries force after some slack and breaks (force 0) above a
 * break force, and the default 10 kN / 24-bit load cell with optional
 * deterministic noise. */
#ifndef FW_HARNESS_H
#define FW_HARNESS_H

#include <stdbool.h>         /* bool */
#include <stdint.h>          /* uint32_t */
#include "hal/hal.h"         /* hal_sample_t, struct can_frame */

typedef struct {
    double pos_nm;           /* crosshead, true */
    double vel_nm_per_s;
    double tau_s;            /* drive velocity lag */
    double k_mN_per_nm;      /* specimen stiffness; 0: no specimen */
    double slack_nm;         /* travel from the start before the specimen carries */
    double break_mN;         /* the specimen breaks when the force passes this */
    double start_nm;         /* where the slack is measured from */
    bool broken;
    uint32_t break_tick;     /* hal tick of the fracture */
    double force_mN;         /* true force */
    double peak_mN;          /* largest true force */
    double noise_mN;         /* rms of the added noise (deterministic) */
    uint32_t noise_state;
    double offset_mN;        /* load cell zero offset (the tare removes it) */
    double extra_mN;         /* force added on top (overload tests) */
    bool jammed;             /* the crosshead cannot move */
    uint8_t inputs;          /* HAL_IN_* */
    bool sensor_on;          /* samples are produced */
    bool heartbeat_on;       /* the silence counter restarts every 100 ticks */
    uint32_t silence;        /* what hal_peer_silence_ticks() says next */
    uint8_t seq;
    int32_t adc_override;    /* when != 0, the ADC reads this */
    int32_t encoder_offset_counts; /* added to the encoder's count (a skipped counter) */
} fw_plant_t;

extern fw_plant_t fw_plant;
extern hal_sample_t fw_feed; /* the sample the next tick reads */

/* Default plant, mock reset, ctl_init(). */
void fw_boot(void);
/* Right after fw_boot(): the crosshead is at pos_nm (and the specimen's
 * start there), as if it had been there at power-on (an encoder never jumps). */
void fw_place(double pos_nm);
void fw_step(void);
void fw_steps(uint32_t n);
/* Step until the controller's state is `state` or n ticks passed; true if reached. */
bool fw_run_until_state(uint8_t state, uint32_t n);

/* Frames to the controller. */
void fw_send_cmd(uint8_t command, int32_t argument);
void fw_send_nmt(uint8_t command, uint8_t node);
void fw_send_sdo(uint8_t cs, uint16_t index, uint8_t sub, uint32_t data);
/* The default calibration's conversions, in doubles (the test's reference). */
double fw_mN_per_count(void);
double fw_nm_per_count(void);

#endif /* FW_HARNESS_H */

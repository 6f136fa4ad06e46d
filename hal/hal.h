/* hal.h - the firmware's only door to the world.
 *
 * The controller sees the machine through these calls and nothing else: the
 * load-cell ADC, the crosshead encoder, the motor drive, the digital inputs
 * (limit switches, E-stop), the tick clock and its own CAN port. A board port
 * implements them on peripherals; hal_sim.c implements them over CAN, reaching
 * the plant node's sensors and drive exactly as a controller board reaches a
 * networked servo drive and load-cell amplifier.
 *
 * Timing contract (one control tick, 1 kHz):
 *   hal_sample_read()  the newest sensor sample (taken at the previous SYNC);
 *   ... control ...
 *   hal_drive_write()  the drive command, latched by the drive at the next SYNC;
 *   hal_can_send()     SYNC, telemetry, EMCY, ... */
#ifndef HAL_H
#define HAL_H

#include <stdbool.h>         /* bool */
#include <stdint.h>          /* int32_t, uint8_t, uint32_t */
#include "proto/can_frame.h" /* struct can_frame */

/* Digital input bits (HAL_IN_*), active high: 1 means the condition is present. */
#define HAL_IN_LIMIT_LOWER 0x01U /* lower travel limit switch hit */
#define HAL_IN_LIMIT_UPPER 0x02U /* upper travel limit switch hit */
#define HAL_IN_ESTOP 0x04U       /* emergency stop pressed (or its loop open) */
#define HAL_IN_DRIVE_FAULT 0x08U /* the drive reports a fault of its own */

typedef struct {
    int32_t adc_counts;     /* load-cell ADC, signed 24-bit two's complement */
    int32_t encoder_counts; /* crosshead encoder, counts since power-on */
    uint8_t inputs;         /* HAL_IN_* bits */
    uint8_t seq;            /* sample counter, modulo 16: gaps mean lost samples */
    bool fresh;             /* true when the sample is new since the last read */
} hal_sample_t;

/* Called once before the first tick. */
void hal_init(void);

/* Ticks (ms) since hal_init; the firmware's only time base. */
uint32_t hal_ticks(void);

/* The newest sensor sample; sample->fresh says whether it is new. */
void hal_sample_read(hal_sample_t *sample);

/* Command the drive: crosshead velocity (positive = pulling, grips apart) and
 * enable. enable=false must stop the motor whatever the velocity. */
void hal_drive_write(int32_t velocity_nm_per_s, bool enable);

/* Ticks since the drive/sensor node last proved it is alive (its heartbeat);
 * UINT32_MAX before the first one. */
uint32_t hal_peer_silence_ticks(void);

/* The controller's own CAN traffic (host commands in; SYNC, telemetry, EMCY out).
 * hal_can_send returns false when the frame could not be queued. */
bool hal_can_send(const struct can_frame *frame);
bool hal_can_receive(struct can_frame *frame);

/* The CAN controller is bus-off (ISO 11898-1: its transmit error counter
 * passed 255): it neither sends nor receives until it has recovered. A port
 * that cannot tell says false. */
bool hal_can_bus_off(void);

#endif /* HAL_H */

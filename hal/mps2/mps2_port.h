/* mps2_port.h - the board's CAN port: frames over the UART as SLCAN lines.
 *
 * A can_port_t (hal/can_port.h) for hal_sim.c, so that the board reaches the
 * plant's sensors and drive over CAN exactly as the simulated controller
 * does: send writes the frame's line at once; receive takes the frames that
 * the board's line reader (mps2_main.c) queued here. */
#ifndef MPS2_PORT_H
#define MPS2_PORT_H

#include <stdbool.h>         /* bool */
#include <stdint.h>          /* uint32_t */
#include "hal/can_port.h"    /* can_port_t */
#include "proto/can_frame.h" /* struct can_frame */

/* Frames that may wait between two ticks; the lockstep host never sends more
 * (docs/mcu.md). A power of two. */
#define MPS2_PORT_QUEUE_LEN 16U

typedef struct {
    uint32_t queue_overruns; /* frames lost: the queue was full */
    uint32_t tx_refused;     /* frames with no SLCAN form */
    uint32_t tx_clocks;      /* processor clocks spent writing lines (lockstep: a
                                free-running count, wraps at 2^32) */
} mps2_port_stats_t;

can_port_t *mps2_port(void);
/* Queue a received frame; false (and counted) when the queue is full. */
bool mps2_port_push(const struct can_frame *frame);
/* True from a SYNC sent until a SENSOR is queued: a tick that begins so
 * lacks the sample of the last SYNC (the host firmware's sensor_late). */
bool mps2_port_awaiting_sensor(void);
/* Forget every queued frame. */
void mps2_port_clear(void);
const mps2_port_stats_t *mps2_port_stats(void);

#endif /* MPS2_PORT_H */

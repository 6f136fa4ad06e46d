/* console_rx.h - what a host node hears from the machine: a frame decoded into
 * the message it carries, once, for the batch console (console.c) and the
 * operator's session (operator.c) alike; each then acts on the message in
 * its own way. */
#ifndef CONSOLE_RX_H
#define CONSOLE_RX_H

#include <stdint.h>     /* uint8_t */
#include <linux/can.h>  /* struct can_frame */
#include "proto/proto.h" /* proto_*_t, proto_err_t */

typedef enum {
    CONSOLE_RX_NONE,         /* traffic between other nodes */
    CONSOLE_RX_SYNC,
    CONSOLE_RX_HEARTBEAT,    /* the controller's */
    CONSOLE_RX_SDO,          /* the controller's answer */
    CONSOLE_RX_STATUS,
    CONSOLE_RX_TELEM_FORCE,
    CONSOLE_RX_TELEM_MOTION,
    CONSOLE_RX_RESULT,
    CONSOLE_RX_EMCY,         /* the controller's or the plant's (node) */
} console_rx_kind_t;

typedef struct {
    console_rx_kind_t kind;
    uint8_t node;            /* EMCY: who sent it */
    union {
        proto_heartbeat_t heartbeat;
        proto_sdo_t sdo;
        proto_status_t status;
        proto_telem_force_t force;
        proto_telem_motion_t motion;
        proto_result_t result;
        proto_emcy_t emcy;
    } m;
} console_rx_t;

/* The message f carries for a host node: PROTO_OK with rx filled in (kind
 * CONSOLE_RX_NONE for a frame not meant for it), or the decoder's error for a
 * malformed frame (kind CONSOLE_RX_NONE). */
proto_err_t console_rx_decode(const struct can_frame *f, console_rx_t *rx);

#endif /* CONSOLE_RX_H */

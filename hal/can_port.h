/* can_port.h - one node's attachment to a CAN bus, whatever carries the frames.
 *
 * Every node (firmware HAL, plant, console) talks to the bus through a can_port_t.
 * A backend (in-process, SocketCAN, UDP multicast) fills in the ops; callers
 * never know which one they have. As on SocketCAN, a port does not receive the
 * frames it sent itself. */
#ifndef CAN_PORT_H
#define CAN_PORT_H

#include <stdint.h>          /* uint32_t, uint64_t */
#include "proto/can_frame.h" /* struct can_frame */

typedef enum {
    CAN_OK = 0,
    CAN_EMPTY = 1,   /* recv: nothing waiting */
    CAN_FULL = -1,   /* send: a receiver's queue overflowed (frame lost there) */
    CAN_EINVAL = -2, /* send: malformed frame (dlc > 8, id out of range) */
    CAN_EIO = -3,    /* transport error; see the backend's counters */
} can_status_t;

typedef struct {
    uint32_t tx_frames;
    uint32_t rx_frames;
    uint32_t rx_overruns;  /* frames lost because this port's queue was full */
    uint32_t tx_rejected;  /* malformed frames refused by send */
    uint32_t rx_malformed; /* malformed frames dropped on receive */
} can_port_stats_t;

typedef struct can_port can_port_t;

typedef struct {
    can_status_t (*send)(can_port_t *port, const struct can_frame *frame);
    can_status_t (*recv)(can_port_t *port, struct can_frame *frame);
    /* Optional (NULL: never blocks): wait up to timeout_us for a frame to
     * receive. CAN_OK when one is waiting, CAN_EMPTY on timeout. */
    can_status_t (*wait)(can_port_t *port, uint32_t timeout_us);
} can_port_ops_t;

struct can_port {
    const can_port_ops_t *ops;
    void *backend; /* the backend's own state */
    const char *name;
    can_port_stats_t stats;
};

static inline can_status_t can_send(can_port_t *port, const struct can_frame *frame)
{
    return port->ops->send(port, frame);
}

/* Non-blocking: CAN_OK with a frame, or CAN_EMPTY. */
static inline can_status_t can_recv(can_port_t *port, struct can_frame *frame)
{
    return port->ops->recv(port, frame);
}

/* Block until a frame is waiting or timeout_us has passed (CAN_OK / CAN_EMPTY).
 * A backend without a wait op (the in-process bus) answers CAN_OK at once: its
 * frames are either queued already or will not come while the caller waits. */
static inline can_status_t can_wait(can_port_t *port, uint32_t timeout_us)
{
    return port->ops->wait ? port->ops->wait(port, timeout_us) : CAN_OK;
}

/* A well-formed classical frame: dlc <= 8, 11-bit id < 0x800 unless EFF. */
static inline int can_frame_valid(const struct can_frame *frame)
{
    if (frame->can_dlc > 8)
        return 0;
    if (frame->can_id & CAN_EFF_FLAG)
        return (frame->can_id & ~(CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) <= 0x1FFFFFFFU;
    return (frame->can_id & ~(CAN_RTR_FLAG | CAN_ERR_FLAG)) <= CAN_SFF_MASK;
}

#endif /* CAN_PORT_H */

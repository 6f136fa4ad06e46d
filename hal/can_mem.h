/* can_mem.h - the in-process CAN bus: deterministic, for lockstep runs and tests.
 *
 * Delivery order (the contract lockstep runs rely on):
 *  - can_send() copies the frame at once into the queue of every *other* open
 *    port, in the order the ports were opened; the sender never gets it back;
 *  - each queue is FIFO, so every receiver sees all frames in global send order;
 *  - a full queue drops the new frame for that receiver only and counts an
 *    overrun on it (the send returns CAN_FULL, other receivers still get it);
 *  - the tap, if set, sees every accepted frame once, before any receiver;
 *  - the loss model, if set, may take a frame before all that: nobody sees it
 *    (fault injection: a lossy link; the send still returns CAN_OK).
 * Nothing here allocates: the bus and its queues are one caller-owned struct. */
#ifndef CAN_MEM_H
#define CAN_MEM_H

#include <stdbool.h>  /* bool */
#include <stdint.h>   /* uint32_t */
#include "can_port.h" /* can_port_t */

#define CAN_MEM_MAX_PORTS 8
#define CAN_MEM_QUEUE_LEN 256 /* frames; a power of two */

typedef void (*can_tap_fn)(void *ctx, const can_port_t *sender, const struct can_frame *frame);
/* true: the frame is lost */
typedef bool (*can_drop_fn)(void *ctx, const can_port_t *sender, const struct can_frame *frame);

typedef struct {
    struct can_frame frames[CAN_MEM_QUEUE_LEN];
    uint32_t head, tail; /* free-running; count = tail - head */
} can_mem_queue_t;

typedef struct can_mem_bus {
    can_port_t ports[CAN_MEM_MAX_PORTS];
    can_mem_queue_t queues[CAN_MEM_MAX_PORTS];
    uint32_t port_count;
    can_tap_fn tap;
    void *tap_ctx;
    can_drop_fn drop;
    void *drop_ctx;
    uint32_t dropped; /* frames the loss model took */
} can_mem_bus_t;

void can_mem_bus_init(can_mem_bus_t *bus);
/* Returns the new port, or NULL when all CAN_MEM_MAX_PORTS are taken. */
can_port_t *can_mem_port_open(can_mem_bus_t *bus, const char *name);
void can_mem_set_tap(can_mem_bus_t *bus, can_tap_fn tap, void *ctx);
/* The loss model (NULL: none), asked once per accepted frame. */
void can_mem_set_drop(can_mem_bus_t *bus, can_drop_fn drop, void *ctx);
/* Frames waiting in a port's queue. */
uint32_t can_mem_pending(const can_port_t *port);

#endif /* CAN_MEM_H */

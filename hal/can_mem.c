/* can_mem.c - the in-process CAN bus (see can_mem.h for the delivery order). */
#include "can_mem.h"
#include <string.h> /* memset */

/* A port's backend pointer is its bus; its queue is the one at the port's own
 * place in bus->ports, so no extra storage is needed. */
static can_mem_bus_t *bus_of(const can_port_t *port, uint32_t *index)
{
    can_mem_bus_t *bus = (can_mem_bus_t *)port->backend;
    *index = (uint32_t)(port - bus->ports);
    return bus;
}

static can_status_t mem_send(can_port_t *port, const struct can_frame *frame)
{
    uint32_t self;
    can_mem_bus_t *bus = bus_of(port, &self);
    if (!can_frame_valid(frame)) {
        port->stats.tx_rejected++;
        return CAN_EINVAL;
    }
    struct can_frame copy = *frame;
    /* Bytes past the dlc are not part of the frame: zero them so that what a
     * receiver sees never depends on the sender's stack garbage. */
    memset(copy.data + copy.can_dlc, 0, (size_t)(CAN_MAX_DLEN - copy.can_dlc));
    copy.__pad = copy.__res0 = copy.len8_dlc = 0;
    port->stats.tx_frames++;
    /* A frame the loss model takes never reached the wire: no receiver and no
     * tap (a bus monitor) sees it, and the sender cannot tell. */
    if (bus->drop && bus->drop(bus->drop_ctx, port, &copy)) {
        bus->dropped++;
        return CAN_OK;
    }
    if (bus->tap)
        bus->tap(bus->tap_ctx, port, &copy);
    can_status_t status = CAN_OK;
    for (uint32_t i = 0; i < bus->port_count; i++) {
        if (i == self)
            continue;
        can_mem_queue_t *q = &bus->queues[i];
        if (q->tail - q->head >= CAN_MEM_QUEUE_LEN) {
            bus->ports[i].stats.rx_overruns++;
            status = CAN_FULL;
            continue;
        }
        q->frames[q->tail % CAN_MEM_QUEUE_LEN] = copy;
        q->tail++;
    }
    return status;
}

static can_status_t mem_recv(can_port_t *port, struct can_frame *frame)
{
    uint32_t self;
    can_mem_bus_t *bus = bus_of(port, &self);
    can_mem_queue_t *q = &bus->queues[self];
    if (q->tail == q->head)
        return CAN_EMPTY;
    *frame = q->frames[q->head % CAN_MEM_QUEUE_LEN];
    q->head++;
    port->stats.rx_frames++;
    return CAN_OK;
}

static const can_port_ops_t mem_ops = { .send = mem_send, .recv = mem_recv };

void can_mem_bus_init(can_mem_bus_t *bus)
{
    memset(bus, 0, sizeof *bus);
}

can_port_t *can_mem_port_open(can_mem_bus_t *bus, const char *name)
{
    if (bus->port_count >= CAN_MEM_MAX_PORTS)
        return NULL;
    can_port_t *port = &bus->ports[bus->port_count++];
    port->ops = &mem_ops;
    port->backend = bus;
    port->name = name;
    return port;
}

void can_mem_set_drop(can_mem_bus_t *bus, can_drop_fn drop, void *ctx)
{
    bus->drop = drop;
    bus->drop_ctx = ctx;
}

void can_mem_set_tap(can_mem_bus_t *bus, can_tap_fn tap, void *ctx)
{
    bus->tap = tap;
    bus->tap_ctx = ctx;
}

uint32_t can_mem_pending(const can_port_t *port)
{
    uint32_t self;
    const can_mem_bus_t *bus = bus_of(port, &self);
    return bus->queues[self].tail - bus->queues[self].head;
}

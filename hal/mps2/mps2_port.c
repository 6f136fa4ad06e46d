/* mps2_port.c - the board's CAN port over the UART (see mps2_port.h). */
#include "mps2_port.h"
#include "hal/slcan.h" /* slcan_frame_ok, slcan_emit */
#include "proto/proto.h" /* PROTO_ID_SYNC, PROTO_ID_SENSOR */
#include "mps2_tick.h" /* mps2_tick_counter, mps2_tick_clocks */
#include "mps2_uart.h" /* mps2_uart_put, mps2_uart_count_tx */

typedef struct {
    can_port_t port;
    struct can_frame queue[MPS2_PORT_QUEUE_LEN];
    volatile uint32_t head, tail; /* free-running: the receive interrupt moves tail, the loop head */
    volatile bool awaiting_sensor; /* a SYNC went out, its SENSOR has not come */
    mps2_port_stats_t stats;
} mps2_port_t;

static mps2_port_t board_port;

/* slcan_emit's sink: the UART's transmit register, one character at a time
 * as the text is made (inlined: no buffer, no call per character) */
__attribute__((always_inline)) static inline void put_uart(void *sink, char c)
{
    (void)sink;
    mps2_uart_put(c);
}

static can_status_t port_send(can_port_t *port, const struct can_frame *frame)
{
    const uint32_t t0 = mps2_tick_counter();
    if (!slcan_frame_ok(frame)) {
        board_port.stats.tx_refused++;
        port->stats.tx_rejected++;
        return CAN_EINVAL;
    }
    mps2_uart_count_tx((uint32_t)slcan_emit(frame, put_uart, 0));
    port->stats.tx_frames++;
    if (frame->can_id == PROTO_ID_SYNC)
        board_port.awaiting_sensor = true;
    board_port.stats.tx_clocks += mps2_tick_clocks(t0, mps2_tick_counter());
    return CAN_OK;
}

static can_status_t port_recv(can_port_t *port, struct can_frame *frame)
{
    if (board_port.head == board_port.tail)
        return CAN_EMPTY;
    *frame = board_port.queue[board_port.head % MPS2_PORT_QUEUE_LEN];
    board_port.head++;
    port->stats.rx_frames++;
    return CAN_OK;
}

static const can_port_ops_t port_ops = { .send = port_send, .recv = port_recv, .wait = 0 };

can_port_t *mps2_port(void)
{
    board_port.port.ops = &port_ops;
    board_port.port.name = "uart0-slcan";
    return &board_port.port;
}

bool mps2_port_push(const struct can_frame *frame)
{
    if (board_port.tail - board_port.head >= MPS2_PORT_QUEUE_LEN) {
        board_port.stats.queue_overruns++;
        board_port.port.stats.rx_overruns++;
        return false;
    }
    board_port.queue[board_port.tail % MPS2_PORT_QUEUE_LEN] = *frame;
    board_port.tail++;
    if (frame->can_id == PROTO_ID_SENSOR)
        board_port.awaiting_sensor = false;
    return true;
}

bool mps2_port_awaiting_sensor(void)
{
    return board_port.awaiting_sensor;
}

void mps2_port_clear(void)
{
    board_port.head = board_port.tail;
}

const mps2_port_stats_t *mps2_port_stats(void)
{
    return &board_port.stats;
}

/* hal_sim.c - the HAL over CAN, for the simulated controller (see hal_sim.h). */
#include "hal_sim.h"
#include <stddef.h>            /* NULL */
#include "proto/proto.h"       /* proto_decode_sensor, proto_encode_drive_cmd, IDs */
#include "hal.h"               /* the interface implemented here */

typedef struct {
    can_port_t *port;
    uint32_t ticks;
    hal_sample_t sample;     /* the newest; .fresh until read */
    bool have_seq;
    uint8_t last_seq;
    bool heard;              /* a plant heartbeat has arrived */
    uint32_t last_heartbeat_tick;
    uint8_t drive_seq;
    struct can_frame fifo[HAL_SIM_FIFO_LEN];
    uint32_t head, tail;     /* free-running; count = tail - head */
    bool bus_off;            /* injected: off the bus, nothing in or out */
    hal_sim_stats_t stats;
} hal_sim_t;

static hal_sim_t sim;

void hal_sim_attach(can_port_t *port)
{
    sim = (hal_sim_t){ 0 };
    sim.port = port;
}

void hal_sim_set_bus_off(bool off)
{
    sim.bus_off = off;
}

const hal_sim_stats_t *hal_sim_stats(void)
{
    return &sim.stats;
}

static void on_sensor(const struct can_frame *f)
{
    proto_sensor_t m;
    if (proto_decode_sensor(f, &m) != PROTO_OK) {
        sim.stats.malformed++;
        return;
    }
    sim.stats.sensor_frames++;
    /* 4-bit counter: (seq - last - 1) mod 16 samples never arrived */
    if (sim.have_seq)
        sim.stats.seq_gaps += (uint32_t)((m.seq - sim.last_seq - 1U) & 0x0FU);
    sim.have_seq = true;
    sim.last_seq = m.seq;
    if (sim.sample.fresh)
        sim.stats.samples_overwritten++;
    sim.sample = (hal_sample_t){
        .adc_counts = m.adc_counts, .encoder_counts = m.encoder_counts,
        .inputs = m.inputs, .seq = m.seq, .fresh = true,
    };
}

static void on_heartbeat(const struct can_frame *f)
{
    proto_heartbeat_t m;
    if (proto_decode_heartbeat(f, PROTO_NODE_PLANT, &m) != PROTO_OK) {
        sim.stats.malformed++;
        return;
    }
    sim.stats.heartbeats++;
    sim.heard = true;
    sim.last_heartbeat_tick = sim.ticks;
}

static void to_fifo(const struct can_frame *f)
{
    if (sim.tail - sim.head >= HAL_SIM_FIFO_LEN) {
        sim.stats.fifo_overruns++;
        return;
    }
    sim.fifo[sim.tail % HAL_SIM_FIFO_LEN] = *f;
    sim.tail++;
    sim.stats.fifo_frames++;
}

void hal_sim_tick(void)
{
    sim.ticks++;
    if (sim.port == NULL)
        return;
    struct can_frame f;
    while (can_recv(sim.port, &f) == CAN_OK) {
        if (sim.bus_off) { /* a bus-off controller takes no part in the bus */
            sim.stats.bus_off_lost++;
            continue;
        }
        sim.stats.rx_frames++;
        /* An RTR frame on a plant id is the plant's and malformed (the decoder
         * refuses it); an extended id is nobody's here and goes on. */
        uint32_t id = f.can_id & ~CAN_RTR_FLAG;
        if (id == PROTO_ID_SENSOR)
            on_sensor(&f);
        else if (id == PROTO_ID_HEARTBEAT(PROTO_NODE_PLANT))
            on_heartbeat(&f);
        else
            to_fifo(&f);
    }
}

/* ---- hal.h ---------------------------------------------------------------------- */
void hal_init(void)
{
    /* nothing to set up: the port was attached before; ticks keep counting */
}

uint32_t hal_ticks(void)
{
    return sim.ticks;
}

void hal_sample_read(hal_sample_t *sample)
{
    *sample = sim.sample;
    sim.sample.fresh = false;
}

uint32_t hal_peer_silence_ticks(void)
{
    return sim.heard ? sim.ticks - sim.last_heartbeat_tick : UINT32_MAX;
}

bool hal_can_send(const struct can_frame *frame)
{
    if (sim.port == NULL || sim.bus_off) {
        sim.stats.tx_failed++;
        return false;
    }
    if (can_send(sim.port, frame) != CAN_OK) {
        sim.stats.tx_failed++;
        return false;
    }
    sim.stats.tx_frames++;
    return true;
}

void hal_drive_write(int32_t velocity_nm_per_s, bool enable)
{
    struct can_frame f;
    proto_drive_cmd_t m = { .velocity_nm_per_s = enable ? velocity_nm_per_s : 0, .enable = enable,
                            .seq = sim.drive_seq++ };
    proto_encode_drive_cmd(&f, &m);
    sim.stats.drive_cmds++;
    hal_can_send(&f);
}

bool hal_can_bus_off(void)
{
    return sim.bus_off;
}

bool hal_can_receive(struct can_frame *frame)
{
    if (sim.tail == sim.head)
        return false;
    *frame = sim.fifo[sim.head % HAL_SIM_FIFO_LEN];
    sim.head++;
    return true;
}

/* plant_node.c - the plant's CAN node (see plant_node.h). */
#include "plant_node.h"
#include <math.h>                /* llround */
#include <stdio.h>               /* snprintf */
#include "proto/proto.h"         /* codec: SYNC, DRIVE_CMD, SENSOR, heartbeat */

int plant_node_config_from_params(plant_node_config_t *cfg, const hparams_t *hp, char *err,
                                  size_t err_len)
{
    static const hparam_id_t used[] = { HPARAM_PLANT_HEARTBEAT_MS, HPARAM_FAULT_HEARTBEAT_STOP_AT_S,
                                        HPARAM_FAULT_SENSOR_STOP_AT_S, HPARAM_FAULT_SENSOR_CORRUPT_AT_S,
                                        HPARAM_FAULT_SENSOR_CORRUPT_MS, HPARAM_FAULT_SENSOR_CORRUPT_MODE };
    for (size_t i = 0; i < sizeof used / sizeof used[0]; i++) {
        const hparam_desc_t *d = &hparam_table[used[i]];
        double v = hp->v[used[i]];
        if (!(v >= d->min && v <= d->max)) {
            snprintf(err, err_len, "%s = %g %s is outside its range %g .. %g", d->key, v, d->unit,
                     d->min, d->max);
            return -1;
        }
    }
    double hb = hp->v[HPARAM_PLANT_HEARTBEAT_MS];
    if (hb != (double)(uint32_t)hb) {
        snprintf(err, err_len, "plant_heartbeat_ms = %g must be a whole number of ms (SYNCs)", hb);
        return -1;
    }
    double mode = hp->v[HPARAM_FAULT_SENSOR_CORRUPT_MODE];
    if (mode != 1.0 && mode != 2.0) {
        snprintf(err, err_len, "fault_sensor_corrupt_mode = %g must be 1 (wrong length) or 2 (out of range)", mode);
        return -1;
    }
    *cfg = (plant_node_config_t){
        .heartbeat_ms = (uint32_t)hb,
        .heartbeat_stop_at_s = hp->v[HPARAM_FAULT_HEARTBEAT_STOP_AT_S],
        .sensor_stop_at_s = hp->v[HPARAM_FAULT_SENSOR_STOP_AT_S],
        .sensor_corrupt_at_s = hp->v[HPARAM_FAULT_SENSOR_CORRUPT_AT_S],
        .sensor_corrupt_s = hp->v[HPARAM_FAULT_SENSOR_CORRUPT_MS] * 1e-3,
        .sensor_corrupt_mode = (uint8_t)mode,
    };
    return 0;
}

static int64_t stop_ns(double at_s)
{
    return at_s < 0.0 ? INT64_MAX : (int64_t)llround(at_s * 1e9);
}

void plant_node_init(plant_node_t *node, can_port_t *port, plant_t *plant,
                     const plant_node_config_t *cfg)
{
    *node = (plant_node_t){ .port = port, .plant = plant, .cfg = *cfg };
    if (node->cfg.heartbeat_ms == 0)
        node->cfg.heartbeat_ms = 1; /* documented as >= 1; never divide by 0 */
    node->heartbeat_stop_ns = stop_ns(cfg->heartbeat_stop_at_s);
    node->sensor_stop_ns = stop_ns(cfg->sensor_stop_at_s);
    node->corrupt_from_ns = stop_ns(cfg->sensor_corrupt_at_s);
    node->corrupt_until_ns = cfg->sensor_corrupt_at_s < 0.0 ? INT64_MAX
                                                            : node->corrupt_from_ns + stop_ns(cfg->sensor_corrupt_s);
}

/* Node time = ticks of machine time x 1 ms: SYNCs acted on, and the ticks that
 * passed without one (plant_node_advance). */
static int64_t now_ns(const plant_node_t *node)
{
    return (int64_t)node->ticks * PLANT_NODE_TICK_NS;
}

static void send(plant_node_t *node, const struct can_frame *f)
{
    if (can_send(node->port, f) != CAN_OK)
        node->stats.tx_errors++;
}

static void send_heartbeat(plant_node_t *node, uint8_t state)
{
    if (now_ns(node) >= node->heartbeat_stop_ns)
        return;
    struct can_frame f;
    proto_encode_heartbeat(&f, PROTO_NODE_PLANT, &(proto_heartbeat_t){ .state = state });
    send(node, &f);
    node->stats.heartbeat_tx++;
}

static void on_drive_cmd(plant_node_t *node, const struct can_frame *f)
{
    proto_drive_cmd_t cmd;
    if (proto_decode_drive_cmd(f, &cmd) != PROTO_OK) {
        node->stats.malformed++;
        return;
    }
    if (node->have_drive_seq && cmd.seq != (uint8_t)(node->last_drive_seq + 1U))
        node->stats.drive_seq_gaps++;
    node->have_drive_seq = true;
    node->last_drive_seq = cmd.seq;
    node->cmd = cmd;
    node->cmd_pending = true; /* the drive takes it at the next SYNC */
    node->stats.drive_cmds++;
}

static void heartbeat_due(plant_node_t *node);

static void on_sync(plant_node_t *node, const struct can_frame *f, uint32_t *steps)
{
    proto_sync_t sync;
    if (proto_decode_sync(f, &sync) != PROTO_OK) {
        node->stats.malformed++;
        return;
    }
    if (node->last_sync_counter != 0) {
        uint8_t expect = node->last_sync_counter >= PROTO_SYNC_COUNTER_MAX
                             ? 1U : (uint8_t)(node->last_sync_counter + 1U);
        if (sync.counter != expect)
            node->stats.sync_counter_gaps++;
    }
    node->last_sync_counter = sync.counter;

    if (node->cmd_pending) {
        plant_command(node->plant, node->cmd.velocity_nm_per_s * 1e-9, node->cmd.enable);
        node->cmd_pending = false;
    }
    plant_step(node->plant, PLANT_NODE_TICK_S);
    node->stats.syncs++;
    node->ticks++;
    (*steps)++;

    /* The sample counter advances with every sample taken, sent or not, so a
     * receiver sees a gap for each one it missed. */
    uint8_t seq = node->sensor_seq;
    node->sensor_seq = (uint8_t)((seq + 1U) & 0x0FU);
    if (now_ns(node) < node->sensor_stop_ns) {
        const plant_sensors_t *s = plant_sensors(node->plant);
        proto_sensor_t m = {
            .encoder_counts = s->encoder_counts,
            .adc_counts = s->adc_counts,
            .inputs = s->inputs,
            .seq = seq,
        };
        const int64_t now = now_ns(node);
        const bool corrupt = now >= node->corrupt_from_ns && now < node->corrupt_until_ns;
        if (corrupt && node->cfg.sensor_corrupt_mode == PLANT_CORRUPT_OUT_OF_RANGE) {
            m.adc_counts = (1 << 23) - 1; /* AdcCounts' largest (24 bits): an amplifier gone wild ... */
            m.encoder_counts = (int32_t)((uint32_t)m.encoder_counts + (1U << 30)); /* ... a counter that skipped */
        }
        struct can_frame out;
        proto_encode_sensor(&out, &m);
        if (corrupt && node->cfg.sensor_corrupt_mode == PLANT_CORRUPT_LENGTH)
            out.can_dlc = 7; /* the last byte (inputs, seq) missing */
        send(node, &out);
        node->stats.sensor_tx++;
        node->stats.sensor_corrupted += corrupt;
    }
    heartbeat_due(node);
}

/* The heartbeat runs on the node's own timer: it goes on while SYNCs stop. */
static void heartbeat_due(plant_node_t *node)
{
    if (node->ticks % node->cfg.heartbeat_ms == 0)
        send_heartbeat(node, PROTO_HB_OPERATIONAL);
}

void plant_node_advance(plant_node_t *node)
{
    /* A command that came without its SYNC is taken at the drive's own cycle:
     * its watchdog is fed by commands, not by SYNCs. */
    if (node->cmd_pending) {
        plant_command(node->plant, node->cmd.velocity_nm_per_s * 1e-9, node->cmd.enable);
        node->cmd_pending = false;
    }
    plant_step(node->plant, PLANT_NODE_TICK_S);
    node->ticks++;
    node->stats.ticks_without_sync++;
    heartbeat_due(node);
}

uint32_t plant_node_process(plant_node_t *node)
{
    uint32_t steps = 0;
    if (!node->booted) {
        node->booted = true;
        send_heartbeat(node, PROTO_HB_BOOTUP);
    }
    struct can_frame f;
    while (can_recv(node->port, &f) == CAN_OK) {
        node->stats.frames_rx++;
        /* Error frames and 29-bit ids are never ours; RTR stays in the id, so
         * a remote request for our ids fails to decode and is counted. */
        if (f.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG))
            continue;
        switch (f.can_id & CAN_SFF_MASK) {
        case PROTO_ID_DRIVE_CMD:
            on_drive_cmd(node, &f);
            break;
        case PROTO_ID_SYNC:
            on_sync(node, &f, &steps);
            break;
        default:
            break; /* another node's traffic */
        }
    }
    return steps;
}

const plant_node_stats_t *plant_node_stats(const plant_node_t *node)
{
    return &node->stats;
}

/* plant_node.h - the plant on the CAN bus: drive command in, sensor frames and heartbeat out.
 *
 * The node answers the controller as a networked servo drive and load-cell
 * amplifier would (CANopen predefined connection set, node PROTO_NODE_PLANT):
 *   DRIVE_CMD (RPDO1)  decoded and latched; applied at the next SYNC;
 *   SYNC               the physics advances exactly PLANT_NODE_TICK_S, then one
 *                      SENSOR (TPDO1) goes out with the new sample, seq + 1 mod 16;
 *   heartbeat 0x702    boot-up (state 0) on the first process call, then
 *                      "operational" after every heartbeat_ms-th SYNC.
 * Everything else on the bus is another node's business and is skipped. A
 * SYNC or DRIVE_CMD that does not decode (length, flags, counter range) is
 * counted as malformed and dropped: it neither steps nor commands anything.
 * All node time is counted in SYNCs, never read from a clock, so a run is
 * deterministic. Faults: from heartbeat_stop_at_s (sensor_stop_at_s) of plant
 * time on, frames due at or after that time are not sent; SENSOR frames due
 * in [sensor_corrupt_at_s, + sensor_corrupt_s) go out corrupted. */
#ifndef PLANT_NODE_H
#define PLANT_NODE_H

#include <stdbool.h>             /* bool */
#include <stddef.h>              /* size_t */
#include <stdint.h>              /* uint32_t, uint8_t, int64_t */
#include "proto/proto.h"         /* proto_drive_cmd_t */
#include "hal/can_port.h"        /* can_port_t */
#include "host/common/hparams.h" /* hparams_t */
#include "plant.h"               /* plant_t */

#define PLANT_NODE_TICK_NS 1000000 /* one SYNC period: 1 ms, the controller's tick */
#define PLANT_NODE_TICK_S 1e-3

typedef enum {
    PLANT_CORRUPT_LENGTH = 1,       /* SENSOR frames 7 bytes long: they do not decode */
    PLANT_CORRUPT_OUT_OF_RANGE = 2, /* ADC at its positive rail, encoder 2^30 counts on */
} plant_corrupt_mode_t;

typedef struct {
    uint32_t heartbeat_ms;        /* heartbeat period, in ticks (ms); >= 1 */
    double heartbeat_stop_at_s;   /* negative = never */
    double sensor_stop_at_s;      /* negative = never */
    double sensor_corrupt_at_s;   /* negative = never; SENSOR frames corrupted from then ... */
    double sensor_corrupt_s;      /* ... for this long ... */
    uint8_t sensor_corrupt_mode;  /* ... as plant_corrupt_mode_t says */
} plant_node_config_t;

typedef struct {
    uint32_t frames_rx;          /* every frame taken from the port */
    uint32_t syncs;              /* SYNCs acted on = physics steps */
    uint32_t drive_cmds;         /* DRIVE_CMDs accepted */
    uint32_t malformed;          /* SYNC / DRIVE_CMD frames that failed to decode */
    uint32_t sync_counter_gaps;  /* SYNC counter not the successor of the last one */
    uint32_t drive_seq_gaps;     /* DRIVE_CMD seq not the successor of the last one */
    uint32_t sensor_tx;          /* SENSOR frames sent (a failed send is also in tx_errors) */
    uint32_t heartbeat_tx;       /* heartbeats sent, boot-up included (likewise) */
    uint32_t sensor_corrupted;   /* SENSOR frames sent corrupted (fault injection) */
    uint32_t ticks_without_sync; /* plant_node_advance() calls: machine time with no SYNC */
    uint32_t tx_errors;          /* sends refused or not delivered everywhere */
} plant_node_stats_t;

typedef struct {
    can_port_t *port;
    plant_t *plant;
    plant_node_config_t cfg;
    int64_t heartbeat_stop_ns, sensor_stop_ns; /* INT64_MAX = never */
    int64_t corrupt_from_ns, corrupt_until_ns;
    uint64_t ticks;              /* machine time in ms: SYNCs acted on + ticks without one */
    bool booted;                 /* boot-up heartbeat done */
    bool cmd_pending;            /* a DRIVE_CMD since the last SYNC */
    proto_drive_cmd_t cmd;       /* the latest one */
    uint8_t sensor_seq;          /* seq of the next SENSOR, mod 16 */
    uint8_t last_sync_counter;   /* 0 = none yet */
    bool have_drive_seq;
    uint8_t last_drive_seq;
    plant_node_stats_t stats;
} plant_node_t;

/* Node settings from plant_heartbeat_ms and the two frame-stop faults: 0, or
 * -1 with a message naming the bad value. */
int plant_node_config_from_params(plant_node_config_t *cfg, const hparams_t *hp, char *err,
                                  size_t err_len);

/* Attach a plant (already plant_init'ed, at time 0) to a port. cfg must come
 * from plant_node_config_from_params() or satisfy the same checks. */
void plant_node_init(plant_node_t *node, can_port_t *port, plant_t *plant,
                     const plant_node_config_t *cfg);

/* Drain the port and act on every frame in arrival order; returns the number
 * of physics steps taken (SYNCs acted on). */
uint32_t plant_node_process(plant_node_t *node);

/* A tick of machine time passed with no SYNC (the controller silent: reset,
 * bus-off, the frame lost): the machine does not stop with it. The plant steps
 * one tick on the drive's last command (one that came without its SYNC is
 * taken now), whose watchdog counts; no SENSOR goes
 * out (samples answer SYNCs); the heartbeat, on its own timer, does. */
void plant_node_advance(plant_node_t *node);

const plant_node_stats_t *plant_node_stats(const plant_node_t *node);

#endif /* PLANT_NODE_H */

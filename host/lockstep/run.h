/* run.h - one virtual tensile test in lockstep: controller, plant and console on
 * the in-process bus, one tick at a time (docs/architecture.md, "Time").
 *
 * run_open() builds and checks everything and writes nothing; run_tick()
 * advances one 1 ms tick; the test is over when console_finished(). Tests use
 * the pieces directly (the plant's ground truth, the console's results). */
#ifndef RUN_H
#define RUN_H

#include <stdbool.h>                /* bool */
#include <stddef.h>                 /* size_t */
#include <stdint.h>                 /* uint64_t */
#include "hal/can_mem.h"            /* can_mem_bus_t */
#include "board_qemu.h"             /* board_qemu_t */
#include "host/console/console.h"   /* console_t */
#include "host/plant/plant.h"       /* plant_t */
#include "host/plant/plant_node.h"  /* plant_node_t */
#include "host/common/settings.h"   /* settings_t */
#include "host/specimen/specimen.h" /* specimen_t */
#include "lib/rng.h"                /* rng_t */

/* Faults of the bus and of whole nodes, which only the runner can stage (the
 * plant's own are the plant's): in run ticks, [from, until), UINT64_MAX for
 * never. From the fault_* host keys (hparams.def). */
typedef struct {
    uint64_t reset_from, reset_until;     /* the controller is down, then boots */
    uint64_t bus_off_from, bus_off_until; /* its CAN controller is off the bus */
    uint64_t drop_from, drop_until;       /* a burst: every frame lost */
    uint64_t host_stop_from;              /* the console goes silent */
    uint64_t drop_below;                  /* random loss: a frame is lost when a draw < this */
    rng_t rng;                            /* the loss model's draws, from the run's seed */
} run_faults_t;

typedef struct {
    settings_t settings;
    char specimen[1024]; /* "elastic", "dem", "dem:model1", ...; "" = the default */
    uint64_t seed;
    double max_time_s;   /* machine time after which the run gives up */
    /* "": the controller is the host-built firmware; else the board's ELF,
     * run under qemu in lockstep (board_qemu.h, docs/mcu.md) */
    char controller_elf[1024];
} run_config_t;

typedef struct {
    run_config_t cfg;
    can_mem_bus_t bus;
    can_port_t *fw_port, *plant_port, *host_port;
    specimen_t *specimen;
    plant_t plant;
    plant_node_t plant_node;
    console_t console;
    uint64_t ticks;
    bool powered; /* the controller has booted (at the first tick) */
    run_faults_t faults;
    uint32_t plant_ticks_without_sync; /* machine ticks the plant stepped with no SYNC */
    bool on_board; /* the controller is the emulated board (cfg.controller_elf) */
    board_qemu_t board;
} run_t;

void run_config_defaults(run_config_t *cfg);
/* The bus's and the nodes' faults of a run's host keys (checked before). */
void run_faults_from_params(run_faults_t *f, const hparams_t *hp, uint64_t seed);
/* The load cell's calibration into the controller's parameters (zero and span
 * counts, as a calibration certificate gives them), unless the user set it. */
void run_calibrate(settings_t *s, const plant_config_t *plant_cfg);
/* The machine a run's settings describe, as every node builds it: the settings
 * checked, the plant's and its node's configuration (with the run's seed), the
 * calibration (run_calibrate). run_open() uses it, and so do the plant and the
 * console processes: the same settings give the same machine in one process or
 * in three. Writes err and returns -1 on a bad setting. */
int run_machine_config(run_config_t *cfg, plant_config_t *plant, plant_node_config_t *node, char *err,
                       size_t err_len);
/* The run's specimen (cfg->specimen, or the default), from its seed. */
specimen_t *run_specimen_create(const run_config_t *cfg, char *err, size_t err_len);
/* Check everything and build the machine in lockstep: 0, or -1 with a message;
 * nothing is written. events may be NULL. The controller powers on at the
 * first run_tick(), so a tap set on r->bus in between sees every frame. */
int run_open(run_t *r, const run_config_t *cfg, const console_events_t *events, char *err, size_t err_len);
/* One tick. Returns true while the test goes on; false also when the board
 * stopped answering (run_error says why). */
bool run_tick(run_t *r);
/* After run_tick() said the test is over: unless it completed, the crosshead
 * is stopped (why: the operator's reason, sent as STOP and reported; NULL
 * after a fault, where the controller has stopped it) and RUN_SETTLE_TICKS
 * more ticks run, so that the stop and the drive's state are in the files,
 * not only in the plant's memory. */
#define RUN_SETTLE_TICKS 200
void run_settle(run_t *r, const char *why);
/* Machine time in seconds. */
double run_time_s(const run_t *r);
/* Why the controller stopped (the board's serial line), NULL while it runs. */
const char *run_error(const run_t *r);
void run_close(run_t *r);

#endif /* RUN_H */

/* run.c - one virtual tensile test in lockstep (see run.h). */
#include "run.h"
#include <math.h>                           /* llround */
#include <string.h>                         /* memset */
#include "firmware/controller.h"            /* ctl_init, ctl_tick */
#include "hal/hal_sim.h"                    /* hal_sim_attach, hal_sim_tick */
#include "host/specimen/specimen_factory.h" /* specimen_create */

static bool drop_frame(void *ctx, const can_port_t *sender, const struct can_frame *frame);

void run_config_defaults(run_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    settings_defaults(&cfg->settings);
    cfg->seed = 1;
    cfg->max_time_s = 3600.0;
}

void run_calibrate(settings_t *s, const plant_config_t *plant_cfg)
{
    /* The host knows its load cell as a calibration certificate would: the
     * counts at zero and at the rated force. The user may override either. */
    const plant_loadcell_config_t *lc = &plant_cfg->loadcell;
    if (!s->fw_set[PARAM_CAL_ZERO_COUNTS])
        s->fw[PARAM_CAL_ZERO_COUNTS] = plant_loadcell_convert(lc, plant_loadcell_bridge_v(lc, 0.0)).counts;
    if (!s->fw_set[PARAM_CAL_SPAN_COUNTS] && !s->fw_set[PARAM_CAL_SPAN_MN]) {
        s->fw[PARAM_CAL_SPAN_MN] = (int32_t)llround(lc->capacity_n * 1e3);
        s->fw[PARAM_CAL_SPAN_COUNTS] =
            plant_loadcell_convert(lc, plant_loadcell_bridge_v(lc, lc->capacity_n)).counts;
    }
}

int run_machine_config(run_config_t *cfg, plant_config_t *plant, plant_node_config_t *node, char *err,
                       size_t err_len)
{
    settings_t *s = &cfg->settings;
    if (settings_check(s, err, err_len) != 0 ||
        plant_config_from_params(plant, &s->hp, s->fw, err, err_len) != 0 ||
        plant_node_config_from_params(node, &s->hp, err, err_len) != 0)
        return -1;
    plant->seed = cfg->seed;
    run_calibrate(s, plant);
    return 0;
}

specimen_t *run_specimen_create(const run_config_t *cfg, char *err, size_t err_len)
{
    const char *name = cfg->specimen[0] ? cfg->specimen : specimen_default_name;
    return specimen_create(name, &cfg->settings, cfg->seed, err, err_len);
}

int run_open(run_t *r, const run_config_t *cfg, const console_events_t *events, char *err, size_t err_len)
{
    memset(r, 0, sizeof *r);
    r->cfg = *cfg;
    settings_t *s = &r->cfg.settings;
    plant_config_t plant_cfg;
    plant_node_config_t node_cfg;
    if (run_machine_config(&r->cfg, &plant_cfg, &node_cfg, err, err_len) != 0)
        return -1;
    r->specimen = run_specimen_create(&r->cfg, err, err_len);
    if (!r->specimen)
        return -1;

    can_mem_bus_init(&r->bus);
    r->fw_port = can_mem_port_open(&r->bus, "controller");
    r->plant_port = can_mem_port_open(&r->bus, "plant");
    r->host_port = can_mem_port_open(&r->bus, "console");
    plant_init(&r->plant, &plant_cfg, r->specimen);
    plant_node_init(&r->plant_node, r->plant_port, &r->plant, &node_cfg);
    console_init(&r->console, r->host_port, s->fw, events);
    console_set_heartbeat(&r->console, (uint32_t)s->hp.v[HPARAM_HOST_HEARTBEAT_MS]);
    run_faults_from_params(&r->faults, &s->hp, r->cfg.seed);
    if (r->faults.drop_below > 0 || r->faults.drop_from != UINT64_MAX)
        can_mem_set_drop(&r->bus, drop_frame, r);
    if (r->cfg.controller_elf[0]) {
        if (board_qemu_start(&r->board, r->cfg.controller_elf, err, err_len) != 0) {
            run_close(r);
            return -1;
        }
        r->on_board = true;
    }
    return 0;
}

/* A time in seconds as a run tick (1 ms); negative = never. */
static uint64_t tick_at(double at_s)
{
    return at_s < 0.0 ? UINT64_MAX : (uint64_t)llround(at_s * 1e3);
}

static uint64_t tick_after(uint64_t from, double ms)
{
    return from == UINT64_MAX ? UINT64_MAX : from + (uint64_t)llround(ms);
}

void run_faults_from_params(run_faults_t *f, const hparams_t *hp, uint64_t seed)
{
    const double *v = hp->v;
    *f = (run_faults_t){ 0 };
    f->reset_from = tick_at(v[HPARAM_FAULT_CONTROLLER_RESET_AT_S]);
    f->reset_until = tick_after(f->reset_from, v[HPARAM_FAULT_CONTROLLER_RESET_MS]);
    f->bus_off_from = tick_at(v[HPARAM_FAULT_BUS_OFF_AT_S]);
    f->bus_off_until = tick_after(f->bus_off_from, v[HPARAM_FAULT_BUS_OFF_MS]);
    f->drop_from = tick_at(v[HPARAM_FAULT_BUS_DROP_AT_S]);
    f->drop_until = tick_after(f->drop_from, v[HPARAM_FAULT_BUS_DROP_MS]);
    f->host_stop_from = tick_at(v[HPARAM_FAULT_HOST_STOP_AT_S]);
    /* p in [0, 1] of the 2^64 draws; 100 % must lose every frame */
    double p = v[HPARAM_FAULT_BUS_DROP_PCT] * 1e-2;
    f->drop_below = p >= 1.0 ? UINT64_MAX : (uint64_t)(p * 18446744073709551616.0);
    /* its own stream: the loss model must not shift the specimen's or the load cell's */
    rng_seed(&f->rng, seed ^ 0x6c6f73735f6275ULL);
}

static bool within(uint64_t t, uint64_t from, uint64_t until)
{
    return t >= from && t < until;
}

/* The loss model (can_mem_set_drop): every frame in a burst, and a random
 * share of the others. One draw per frame, in send order: deterministic. */
static bool drop_frame(void *ctx, const can_port_t *sender, const struct can_frame *frame)
{
    (void)sender;
    (void)frame;
    run_t *r = ctx;
    if (within(r->ticks, r->faults.drop_from, r->faults.drop_until))
        return true;
    return r->faults.drop_below > 0 && rng_next_u64(&r->faults.rng) < r->faults.drop_below;
}

/* The controller's tick, unless it is down (a reset): then its CAN controller
 * takes nothing from the bus, and it boots when the reset is over. */
static void controller_tick(run_t *r)
{
    const run_faults_t *f = &r->faults;
    if (within(r->ticks, f->reset_from, f->reset_until)) {
        struct can_frame lost;
        while (can_recv(r->fw_port, &lost) == CAN_OK) {
        }
        return;
    }
    const bool bus_off = within(r->ticks, f->bus_off_from, f->bus_off_until);
    if (r->on_board) {
        /* The same tick on the board: its power-on ("#i"), then what came for
         * the controller down the serial line, what it sent back onto the bus
         * in its order (board_qemu.h). */
        if ((!r->powered || r->ticks == f->reset_until) && board_qemu_power_on(&r->board, r->fw_port) != 0)
            return;
        r->powered = true;
        (void)board_qemu_tick(&r->board, r->fw_port, bus_off);
        return;
    }
    if (!r->powered || r->ticks == f->reset_until) {
        /* Power-on at the first tick, so that a tap set after run_open() sees
         * the boot-up heartbeat too; after a reset, the same boot. */
        hal_sim_attach(r->fw_port);
        ctl_init();
        r->powered = true;
    }
    hal_sim_set_bus_off(bus_off);
    hal_sim_tick();
    ctl_tick();
}

bool run_tick(run_t *r)
{
    if (run_error(r))
        return false;
    controller_tick(r);
    if (run_error(r))
        return false;
    /* The machine goes on when no SYNC came (the controller down or off the
     * bus, the frame lost): the drive's watchdog is what stops it then. */
    if (plant_node_process(&r->plant_node) == 0) {
        plant_node_advance(&r->plant_node);
        r->plant_ticks_without_sync++;
    }
    console_set_muted(&r->console, r->ticks >= r->faults.host_stop_from);
    console_process(&r->console);
    r->ticks++;
    return !console_finished(&r->console) && run_time_s(r) < r->cfg.max_time_s;
}

void run_settle(run_t *r, const char *why)
{
    if (r->console.phase == CONSOLE_DONE)
        return;
    if (why != NULL)
        console_abort(&r->console, why);
    for (int k = 0; k < RUN_SETTLE_TICKS && !run_error(r); k++)
        (void)run_tick(r);
}

double run_time_s(const run_t *r)
{
    return (double)r->ticks * 1e-3;
}

const char *run_error(const run_t *r)
{
    return r->on_board && r->board.error[0] ? r->board.error : NULL;
}

void run_close(run_t *r)
{
    if (r->on_board)
        (void)board_qemu_stop(&r->board);
    r->on_board = false;
    if (r->specimen)
        r->specimen->ops->destroy(r->specimen);
    r->specimen = NULL;
}

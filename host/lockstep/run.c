/* run.c - one virtual tensile test in lockstep (see run.h). */
#include "run.h"
#include <math.h>                           /* llround */
#include <string.h>                         /* memset */
#include "firmware/controller.h"            /* ctl_init, ctl_tick */
#include "hal/hal_sim.h"                    /* hal_sim_attach, hal_sim_tick */
#include "host/specimen/specimen_factory.h" /* specimen_create */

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
    if (r->cfg.controller_elf[0]) {
        if (board_qemu_start(&r->board, r->cfg.controller_elf, err, err_len) != 0) {
            run_close(r);
            return -1;
        }
        r->on_board = true;
    }
    return 0;
}

bool run_tick(run_t *r)
{
    if (run_error(r))
        return false;
    if (!r->powered) {
        /* Power-on at the first tick, so that a tap set after run_open() sees
         * the boot-up heartbeat too. */
        if (r->on_board) {
            if (board_qemu_power_on(&r->board, r->fw_port) != 0)
                return false;
        } else {
            hal_sim_attach(r->fw_port);
            ctl_init();
        }
        r->powered = true;
    }
    if (r->on_board) {
        /* The same tick on the board: what came for the controller goes down
         * the serial line, what it sent comes back onto the bus in its order. */
        if (board_qemu_tick(&r->board, r->fw_port) != 0)
            return false;
    } else {
        hal_sim_tick();
        ctl_tick();
    }
    plant_node_process(&r->plant_node);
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

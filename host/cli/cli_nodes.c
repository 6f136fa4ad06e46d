/* cli_nodes.c - `tensile firmware`, `tensile plant`, `tensile console`: each node its own process.
 *
 * The three nodes of `tensile run`, each on a real bus (--bus socketcan:vcan0,
 * udp, ...), as three programs: start the plant, then the firmware, then the
 * console; the console ends when the test does, the firmware and the plant
 * when they are told to (SIGTERM / SIGINT) or, for the plant, when the SYNCs
 * have stopped for --idle-exit seconds.
 *
 * Time: the firmware ticks on the wall clock (host/common/paced.h) at --rate ticks
 * per second, 1000 being real time; each tick is 1 ms of machine time
 * whatever the rate. Between two ticks it reads the bus as frames come, which
 * measures the sensor-frame latency (SYNC sent to SENSOR received). The plant
 * steps once per SYNC and the console counts SYNCs, so neither reads a clock
 * for the machine's time; the plant reads one only to account for its own
 * time against the tick (host/plant/plant_timing.h).
 *
 * The sensor timeout of separate processes is NODES_SENSOR_TIMEOUT_MS, not the
 * lockstep run's 5 ms: the firmware boots with it (a board default) and the
 * console downloads it unless --set says otherwise (docs/transports.md). */
#include <errno.h>                          /* errno */
#include <getopt.h>                         /* getopt_long */
#include <inttypes.h>                       /* PRIu64 */
#include <signal.h>                         /* sigaction, SIGTERM, SIGINT */
#include <stdio.h>                          /* fprintf, printf */
#include <stdlib.h>                         /* strtod */
#include <string.h>                         /* strerror */
#include <time.h>                           /* clock_gettime */
#include <unistd.h>                         /* isatty */
#include "firmware/controller.h"            /* ctl_init, ctl_tick, ctl_view */
#include "firmware/params.h"                /* param_get */
#include "hal/can_open.h"                   /* can_open, can_link_t */
#include "hal/hal_sim.h"                    /* hal_sim_attach, hal_sim_tick, hal_sim_stats */
#include "host/console/busload.h"           /* busload_* */
#include "host/console/canlog.h"            /* canlog_write */
#include "cli.h"                            /* exit codes, the three entry points */
#include "cli_options.h"                    /* cli_test_option */
#include "host/console/console.h"           /* console_t */
#include "cli_operator.h"                   /* cli_operator: the interactive console */
#include "host/common/paced.h"              /* paced_*, paced_hist_* */
#include "host/plant/plant.h"               /* plant_t */
#include "host/plant/plant_node.h"          /* plant_node_t */
#include "host/plant/plant_timing.h"        /* plant_timing_t, plant_probe_t */
#include "host/console/results_out.h"       /* results_write_report */
#include "host/lockstep/run.h"              /* run_calibrate */
#include "host/console/run_output.h"        /* run_output_*: the console's files */
#include "host/common/settings.h"           /* settings_t */
#include "host/specimen/specimen_factory.h" /* specimen_create */
#include "proto/proto_text.h"               /* proto_*_name */

/* ---- shared ------------------------------------------------------------------- */
/* The separate processes' sensor timeout: above the scheduling stalls of a
 * shared or loaded host (up to ~33 ms measured, docs/transports.md), below the
 * 300 ms heartbeat timeout. The lockstep run keeps the table's 5 ms. */
#define NODES_SENSOR_TIMEOUT_MS 100

/* Open --bus, or say why not (the edge: codes become messages here). */
/* --rx-loss PCT of a node: the share of good frames its UDP port drops
 * (can_udp_set_rx_loss), for soaks where the kernel has no netem. */
static double rx_loss_pct;

static bool parse_rx_loss(const char *cmd, const char *arg)
{
    return cli_parse_number(cmd, "--rx-loss", arg, 0.0, 100.0, &rx_loss_pct);
}

static int open_bus(const char *cmd, can_link_t *link, const char *name)
{
    can_open_status_t st = can_open(link, name, NULL, cmd);
    if (st == CAN_OPEN_OK && rx_loss_pct > 0.0) {
        if (link->spec.kind != CAN_LINK_UDP) {
            fprintf(stderr, "tensile %s: --rx-loss is for a udp bus only\n", cmd);
            return -1;
        }
        can_udp_set_rx_loss(&link->b.udp, rx_loss_pct * 1e-2, (uint64_t)cmd[0] * 0x100000001ULL);
    }
    if (st == CAN_OPEN_OK)
        return 0;
    if (st == CAN_OPEN_E_SYS)
        fprintf(stderr, "tensile %s: --bus %s: %s: %s\n", cmd, name, can_open_status_name(st),
                strerror(link->sys_errno));
    else
        fprintf(stderr, "tensile %s: --bus %s: %s\n", cmd, name, can_open_status_name(st));
    return -1;
}

static void print_port_stats(const char *who, const can_link_t *link)
{
    const can_port_stats_t *s = &link->port->stats;
    printf("%s: bus %s\n", who, link->port->name);
    printf("%s: tx_frames %u\n%s: rx_frames %u\n", who, s->tx_frames, who, s->rx_frames);
    printf("%s: rx_overruns %u frames\n%s: rx_malformed %u frames\n", who, s->rx_overruns, who, s->rx_malformed);
    printf("%s: bus_state %s\n", who, can_bus_state_name(can_link_bus_state(link)));
    if (link->spec.kind == CAN_LINK_UDP) {
        const can_udp_stats_t *u = &link->b.udp.stats;
        printf("%s: udp_own_dropped %u\n%s: udp_bad_datagrams %u (not msgpack %u, key %u, type %u, frame %u)\n",
               who, u->own, who, u->not_msgpack + u->bad_key + u->bad_type + u->bad_frame, u->not_msgpack,
               u->bad_key, u->bad_type, u->bad_frame);
        printf("%s: udp_refused_decode_max %.1f us\n", who, u->refused_max_ns * 1e-3);
        if (u->rx_lost_by_plan > 0)
            printf("%s: udp_rx_lost_by_plan %u frames (--rx-loss)\n", who, u->rx_lost_by_plan);
    }
}

static void print_rt(const char *who, const paced_rt_t *rt)
{
    printf("%s: sched_fifo %s\n", who, rt->fifo ? "yes" : strerror(rt->fifo_errno));
    printf("%s: mlockall %s\n", who, rt->locked ? "yes" : strerror(rt->lock_errno));
}

/* --cpu N: pin this node to CPU N, or say why not (a usage error). */
static bool pin_cpu(const char *cmd, const char *arg)
{
    double cpu;
    if (!cli_parse_number(cmd, "--cpu", arg, 0, 1023, &cpu))
        return false;
    if (cpu != (int)cpu) {
        fprintf(stderr, "tensile %s: --cpu wants a whole CPU number from 0 to 1023, got '%s'\n", cmd, arg);
        return false;
    }
    int err = paced_pin_cpu((int)cpu);
    if (err != 0) {
        fprintf(stderr, "tensile %s: --cpu %s: %s\n", cmd, arg, strerror(err));
        return false;
    }
    return true;
}

/* ---- the firmware ------------------------------------------------------------- */
/* The firmware's port, as hal_sim sees it: the bus, with the frames that came
 * between two ticks held here (so that their arrival time is known) and the
 * time of each SYNC sent (so that the SENSOR's latency is). */
#define FW_QUEUE_LEN 256U
typedef struct {
    can_port_t port; /* what hal_sim is attached to */
    can_port_t *bus;
    struct can_frame queue[FW_QUEUE_LEN];
    uint32_t head, tail;
    int64_t sync_sent_ns;
    bool awaiting_sensor;
    paced_hist_t sensor_latency;
    uint32_t sensor_late; /* SENSOR frames read only once the next tick had begun */
    uint64_t syncs, sensors; /* SYNCs sent, SENSOR frames received */
    uint64_t behind_max;     /* the most SYNCs unanswered when another went out */
} fw_port_t;

static can_status_t fw_send(can_port_t *port, const struct can_frame *f)
{
    fw_port_t *fp = port->backend;
    can_status_t st = can_send(fp->bus, f);
    if (f->can_id == PROTO_ID_SYNC && st == CAN_OK) {
        fp->sync_sent_ns = paced_now_ns();
        fp->awaiting_sensor = true;
        /* The plant's backlog, exactly: every SYNC gets one SENSOR (a lost one
         * shows as a gap in its sequence counter). */
        uint64_t answered = fp->sensors + hal_sim_stats()->seq_gaps;
        uint64_t unanswered = fp->syncs > answered ? fp->syncs - answered : 0;
        if (fp->sensors > 0 && unanswered > fp->behind_max)
            fp->behind_max = unanswered;
        fp->syncs++;
    }
    port->stats = fp->bus->stats;
    return st;
}

static void stamp(fw_port_t *fp, const struct can_frame *f)
{
    if (f->can_id == PROTO_ID_SENSOR) {
        if (fp->sensors == 0)
            fp->syncs = 1; /* the SYNCs before the plant joined the bus were nobody's to answer */
        fp->sensors++;
    }
    if (f->can_id == PROTO_ID_SENSOR && fp->awaiting_sensor) {
        paced_hist_add(&fp->sensor_latency, paced_now_ns() - fp->sync_sent_ns);
        fp->awaiting_sensor = false;
    }
}

static can_status_t fw_recv(can_port_t *port, struct can_frame *f)
{
    fw_port_t *fp = port->backend;
    if (fp->head != fp->tail) {
        *f = fp->queue[fp->head++ % FW_QUEUE_LEN];
        return CAN_OK;
    }
    can_status_t st = can_recv(fp->bus, f);
    if (st == CAN_OK) {
        if (f->can_id == PROTO_ID_SENSOR && fp->awaiting_sensor)
            fp->sensor_late++;
        stamp(fp, f);
    }
    port->stats = fp->bus->stats;
    return st;
}

static const can_port_ops_t fw_port_ops = { .send = fw_send, .recv = fw_recv, .wait = NULL };

/* Until until_ns (or, with for_sensor, until the SENSOR of the last SYNC has
 * come): take frames off the bus as they come (the queue keeps their order). */
static void fw_pump(fw_port_t *fp, int64_t until_ns, bool for_sensor)
{
    for (;;) {
        int64_t left_ns = until_ns - paced_now_ns();
        if (left_ns <= 0 || fp->tail - fp->head >= FW_QUEUE_LEN || (for_sensor && !fp->awaiting_sensor))
            return;
        if (can_wait(fp->bus, (uint32_t)(left_ns / 1000)) != CAN_OK)
            return;
        struct can_frame f;
        while (fp->tail - fp->head < FW_QUEUE_LEN && can_recv(fp->bus, &f) == CAN_OK) {
            stamp(fp, &f);
            fp->queue[fp->tail++ % FW_QUEUE_LEN] = f;
        }
    }
}

static void firmware_usage(FILE *out)
{
    fprintf(out,
            "usage: tensile firmware --bus NAME [--rate HZ | --stepped] [--duration S] [--no-realtime]\n"
            "                        [--cpu N] [--bitrate BPS]\n\n"
            "Runs the controller firmware as its own node on a real bus, ticking on the wall\n"
            "clock (clock_nanosleep, TIMER_ABSTIME), until SIGTERM/SIGINT or --duration.\n"
            "At the end it prints one line per figure: tick lateness p50/p99/max, missed\n"
            "ticks, sensor-frame latency (SYNC sent to SENSOR received), sequence gaps,\n"
            "the port's counters and the bus load.\n\n"
            "  --bus NAME      socketcan:IFACE, udp, udp6, udp:GROUP[:PORT] (see docs/transports.md)\n"
            "  --rx-loss PCT   drop PCT %% of the good frames received (udp only: soaks, tests)\n"
            "  --rate HZ       ticks per second of wall time (default 1000: real time);\n"
            "                  each tick is 1 ms of machine time whatever the rate\n"
            "  --stepped       no wall clock: each tick follows the SENSOR frame of the last\n"
            "                  one (or 100 ms without it), as fast as the plant answers\n"
            "  --duration S    stop after S seconds of wall time (default: run until signalled)\n"
            "  --no-realtime   do not ask for SCHED_FIFO and mlockall\n"
            "  --cpu N         run on CPU N only (a core of its own: see docs/transports.md)\n"
            "  --bitrate BPS   the bus's bit rate, for the load figure (default 1000000)\n");
}

int cli_firmware(int argc, char **argv)
{
    static const struct option options[] = {
        { "bus", required_argument, NULL, 'b' },      { "rate", required_argument, NULL, 'r' },
        { "duration", required_argument, NULL, 'd' }, { "no-realtime", no_argument, NULL, 'N' },
        { "bitrate", required_argument, NULL, 'B' },  { "stepped", no_argument, NULL, 'P' },
        { "cpu", required_argument, NULL, 'c' },      { "help", no_argument, NULL, 'h' },
        { "rx-loss", required_argument, NULL, 'L' },  { 0, 0, 0, 0 },
    };
    const char *bus = NULL;
    double rate_hz = 1000.0, duration_s = 0.0, bitrate = 1e6;
    bool realtime = true, stepped = false;
    int opt;
    optind = 0; /* glibc: 0 resets getopt's state too (1 keeps its place inside an old argv's -abc) */
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "b:r:d:NB:Pc:h", options, NULL)) != -1) {
        switch (opt) {
        case 'b': bus = optarg; break;
        case 'L':
            if (!parse_rx_loss("firmware", optarg))
                return CLI_EXIT_USAGE;
            break;
        case 'c':
            if (!pin_cpu("firmware", optarg))
                return CLI_EXIT_USAGE;
            break;
        case 'P': stepped = true; break;
        case 'r':
            if (!cli_parse_number("firmware", "--rate", optarg, 1.0, 100000.0, &rate_hz))
                return CLI_EXIT_USAGE;
            break;
        case 'd':
            if (!cli_parse_number("firmware", "--duration", optarg, 0.001, 1e7, &duration_s))
                return CLI_EXIT_USAGE;
            break;
        case 'N': realtime = false; break;
        case 'B':
            if (!cli_parse_number("firmware", "--bitrate", optarg, 10000.0, 1e6, &bitrate))
                return CLI_EXIT_USAGE;
            break;
        case 'h': firmware_usage(stdout); return CLI_EXIT_OK;
        default:
            return cli_bad_option("firmware", argv, firmware_usage);
        }
    }
    if (bus == NULL || optind < argc) {
        fprintf(stderr, "tensile firmware: %s\n", bus ? "unexpected argument" : "--bus is required");
        firmware_usage(stderr);
        return CLI_EXIT_USAGE;
    }
    static can_link_t link;
    if (open_bus("firmware", &link, bus) != 0)
        return CLI_EXIT_USAGE;
    static fw_port_t fp;
    memset(&fp, 0, sizeof fp);
    fp.bus = link.port;
    fp.port.ops = &fw_port_ops;
    fp.port.backend = &fp;
    fp.port.name = link.port->name;
    paced_hist_init(&fp.sensor_latency);
    cli_catch_stop_signals();

    paced_rt_t rt = { 0 };
    if (realtime)
        paced_rt_enter(&rt, 80); /* above the plant's: the tick is the time base */
    hal_sim_attach(&fp.port);
    /* From the first SENSOR on, before any console has configured it: a stall
     * of the plant's process in that window must not fault the controller. */
    param_set_default(PARAM_SENSOR_TIMEOUT_MS, NODES_SENSOR_TIMEOUT_MS);
    ctl_init();
    static paced_t clk;
    paced_init(&clk, (int64_t)(1e9 / rate_hz), paced_now_ns());
    uint64_t max_ticks = duration_s > 0 ? (uint64_t)(duration_s * rate_hz) : UINT64_MAX;
    int64_t end_ns = duration_s > 0 ? paced_now_ns() + (int64_t)(duration_s * 1e9) : INT64_MAX;
    can_bus_state_t bus_state = CAN_BUS_ACTIVE;
    uint64_t ticks = 0;
    while (!cli_stop_signal() && clk.ticks < max_ticks && (!stepped || paced_now_ns() < end_ns)) {
        if (!stepped)
            paced_wait(&clk);
        ticks++;
        hal_sim_tick();
        ctl_tick();
        can_bus_state_t now = can_link_bus_state(&link);
        if (now != bus_state) { /* the node hears of it at once; the log says so */
            fprintf(stderr, "tensile firmware: bus %s -> %s\n", can_bus_state_name(bus_state), can_bus_state_name(now));
            bus_state = now;
        }
        if (stepped) /* the plant's answer is the clock */
            fw_pump(&fp, paced_now_ns() + 100000000, true);
        else /* stop reading a little before the deadline: the wake-up is what we measure */
            fw_pump(&fp, clk.next_ns - 20000, false);
    }
    if (realtime)
        paced_rt_leave(&rt);

    const char *who = "firmware";
    paced_summary_t late, sensor;
    paced_hist_summary(&clk.lateness, &late);
    paced_hist_summary(&fp.sensor_latency, &sensor);
    const hal_sim_stats_t *hs = hal_sim_stats();
    const ctl_view_t *v = ctl_view();
    printf("%s: ticks %" PRIu64 "\n", who, ticks);
    if (realtime)
        print_rt(who, &rt);
    if (stepped) {
        printf("%s: mode stepped (no wall clock)\n", who);
    } else {
        printf("%s: tick_rate %.0f Hz\n", who, rate_hz);
        printf("%s: tick_lateness_p50 %" PRId64 " us\n%s: tick_lateness_p99 %" PRId64 " us\n"
               "%s: tick_lateness_max %" PRId64 " us\n%s: missed_ticks %" PRIu64 "\n",
               who, late.p50_us, who, late.p99_us, who, late.max_us, who, clk.missed);
    }
    printf("%s: sensor_latency_p50 %" PRId64 " us\n%s: sensor_latency_p99 %" PRId64 " us\n"
           "%s: sensor_latency_max %" PRId64 " us\n%s: sensor_frames %" PRIu64 "\n%s: sensor_late %u\n",
           who, sensor.p50_us, who, sensor.p99_us, who, sensor.max_us, who, sensor.count, who, fp.sensor_late);
    printf("%s: sensor_seq_gaps %u samples\n%s: samples_overwritten %u\n%s: hal_fifo_overruns %u\n",
           who, hs->seq_gaps, who, hs->samples_overwritten, who, hs->fifo_overruns);
    printf("%s: sensor_behind_max %" PRIu64 " ticks (SYNCs unanswered when the next went out)\n", who,
           fp.behind_max);
    printf("%s: sensor_timeout %d ms\n", who, (int)param_get(PARAM_SENSOR_TIMEOUT_MS));
    printf("%s: state %s\n%s: fault %s\n", who, proto_state_name(v->state), who, proto_emcy_name(v->fault_code));
    print_port_stats(who, &link);
    busload_machine_cfg_t bc;
    busload_machine_defaults(&bc);
    bc.telemetry_period_ms = (uint32_t)param_get(PARAM_TELEMETRY_PERIOD_MS);
    busload_t bl;
    if (busload_machine(&bl, &bc) == 0)
        printf("%s: bus_load %.1f %% of %.0f bit/s (telemetry every %u ms)\n", who,
               busload_ppm(&bl, (uint32_t)bitrate) / 1e4, bitrate, bc.telemetry_period_ms);
    can_close(&link);
    return CLI_EXIT_OK;
}

/* ---- the plant ---------------------------------------------------------------- */
/* The plant's port, as plant_node sees it: the bus, with the time of each SYNC
 * taken off it and of each SENSOR sent, for plant_timing (the node itself
 * reads no clock). A plant far behind says so on stderr as it happens, at
 * most once a second, as well as in its figures at the end. */
#define PLANT_WARN_TICKS 5 /* behind by this many ticks: say so */
typedef struct {
    can_port_t port;
    can_port_t *bus;
    plant_timing_t timing;
    int64_t warned_ns;
    uint32_t warnings;
    uint32_t syncs;
} plant_port_t;

static bool is_id(const struct can_frame *f, uint32_t id)
{
    return !(f->can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG | CAN_RTR_FLAG)) && (f->can_id & CAN_SFF_MASK) == id;
}

static can_status_t pp_recv(can_port_t *port, struct can_frame *f)
{
    plant_port_t *pp = port->backend;
    can_status_t st = can_recv(pp->bus, f);
    if (st == CAN_EMPTY)
        plant_timing_empty(&pp->timing);
    else if (st == CAN_OK && is_id(f, PROTO_ID_SYNC)) {
        plant_timing_sync(&pp->timing, paced_now_ns());
        pp->syncs++;
    }
    port->stats = pp->bus->stats;
    return st;
}

static can_status_t pp_send(can_port_t *port, const struct can_frame *f)
{
    plant_port_t *pp = port->backend;
    can_status_t st = can_send(pp->bus, f);
    if (is_id(f, PROTO_ID_SENSOR)) {
        int64_t now = paced_now_ns();
        plant_timing_t *t = &pp->timing;
        int64_t answer = plant_timing_sensor(t, now);
        if (!t->stepped && answer >= PLANT_WARN_TICKS * t->period_ns &&
            (pp->warnings == 0 || now - pp->warned_ns >= 1000000000)) {
            paced_summary_t step;
            paced_hist_summary(&t->step, &step);
            fprintf(stderr,
                    "tensile plant: behind the firmware: SYNC %u answered %.1f ms after it came "
                    "(steps so far p99 %" PRId64 " us, max %" PRId64 " us, of the %" PRId64 " us tick)\n",
                    pp->syncs, answer * 1e-6, step.p99_us, step.max_us, t->period_ns / 1000);
            pp->warned_ns = now;
            pp->warnings++;
        }
    }
    port->stats = pp->bus->stats;
    return st;
}

static const can_port_ops_t plant_port_ops = { .send = pp_send, .recv = pp_recv, .wait = NULL };

/* What to change when the plant cannot keep the tick: printed with the probe's
 * figures (the keys named exist in this build). */
static void plant_advice(FILE *out, const plant_probe_t *pr, const paced_rt_t *rt, bool realtime, bool dem)
{
    fprintf(out, "tensile plant: to keep the tick:\n");
    if (pr->shared || !pr->fifo)
        fprintf(out, "  - %s (the step took %" PRId64 " us of wall time for %" PRId64 " us of CPU time)\n",
                realtime && !rt->fifo ? "SCHED_FIFO was refused: run the plant as root or with CAP_SYS_NICE"
                : !realtime ? "drop --no-realtime (SCHED_FIFO keeps other processes off the plant's core)"
                            : "other work took the processor: an idle machine, or --cpu N for a core of its own",
                pr->wall.p50_us, pr->cpu.p50_us);
    if (dem) {
        fprintf(out, "  - fewer spheres: larger dem_radius_min_mm / dem_radius_max_mm\n");
        fprintf(out, "  - fewer DEM steps per tick: a smaller dem_steps_per_ms (more mass scaling)\n");
        fprintf(out, "  - more DEM threads (dem_threads=N, the plant's default is 1), where\n"
                     "    the machine has a core for each besides the firmware's\n");
    }
    fprintf(out, "  - a slower wall clock: the firmware's --rate below 1000 with the same --rate here, or\n"
                 "    --stepped on both (each tick waits for the plant)\n");
    fprintf(out, "  - or the lockstep run, `tensile run`, which has no wall clock to keep\n");
}

static void plant_usage(FILE *out)
{
    fprintf(out,
            "usage: tensile plant --bus NAME [--seed N] [--specimen NAME] [--method FILE] [--set KEY=VALUE]...\n"
            "                     [--rate HZ | --stepped] [--idle-exit S] [--no-realtime] [--cpu N]\n\n"
            "Runs the plant node (drive, sensors, specimen) on a real bus: one physics step\n"
            "per SYNC, one SENSOR frame back. Before it joins the bus it times a few steps of\n"
            "a throwaway copy of the specimen against the firmware's tick and refuses to run\n"
            "(exit 1, saying what to change) when a step takes 90 %% of the tick or more (half\n"
            "of it without SCHED_FIFO). It ends on SIGTERM/SIGINT, or when no SYNC has come\n"
            "for --idle-exit seconds after the first (default 2), and prints its counters and\n"
            "its step times against the tick; far behind the firmware, it says so at once.\n"
            "Use the same --seed, --specimen, --method and --set as the console.\n\n"
            "  --rate HZ       the firmware's --rate (default 1000): the tick the plant must keep\n"
            "  --stepped       the firmware runs --stepped: no deadline, the probe only informs\n"
            "  --rx-loss PCT   drop PCT %% of the good frames received (udp only: soaks, tests)\n");
}

int cli_plant(int argc, char **argv)
{
    static const struct option options[] = {
        { "bus", required_argument, NULL, 'b' },       { "seed", required_argument, NULL, 's' },
        { "specimen", required_argument, NULL, 'p' },  { "set", required_argument, NULL, 'S' },
        { "idle-exit", required_argument, NULL, 'i' }, { "no-realtime", no_argument, NULL, 'N' },
        { "cpu", required_argument, NULL, 'c' },       { "rate", required_argument, NULL, 'r' },
        { "stepped", no_argument, NULL, 'P' },         { "help", no_argument, NULL, 'h' },
        { "rx-loss", required_argument, NULL, 'L' },
        CLI_OPTION_METHOD,
        { 0, 0, 0, 0 },
    };
    static run_config_t cfg;
    run_config_defaults(&cfg);
    const char *bus = NULL;
    double idle_exit_s = 2.0, rate_hz = 1000.0;
    bool realtime = true, stepped = false;
    char err[512];
    int opt;
    optind = 0; /* glibc: 0 resets getopt's state too (1 keeps its place inside an old argv's -abc) */
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "b:s:p:S:M:i:Nc:r:Ph", options, NULL)) != -1) {
        int shared = cli_test_option("plant", opt, optarg, &cfg);
        if (shared < 0)
            return CLI_EXIT_USAGE;
        if (shared > 0)
            continue;
        switch (opt) {
        case 'b': bus = optarg; break;
        case 'L':
            if (!parse_rx_loss("plant", optarg))
                return CLI_EXIT_USAGE;
            break;
        case 'c':
            if (!pin_cpu("plant", optarg))
                return CLI_EXIT_USAGE;
            break;
        case 'i':
            if (!cli_parse_number("plant", "--idle-exit", optarg, 0.01, 1e6, &idle_exit_s))
                return CLI_EXIT_USAGE;
            break;
        case 'r':
            if (!cli_parse_number("plant", "--rate", optarg, 1.0, 100000.0, &rate_hz))
                return CLI_EXIT_USAGE;
            break;
        case 'P': stepped = true; break;
        case 'N': realtime = false; break;
        case 'h': plant_usage(stdout); return CLI_EXIT_OK;
        default:
            return cli_bad_option("plant", argv, plant_usage);
        }
    }
    if (bus == NULL || optind < argc) {
        fprintf(stderr, "tensile plant: %s\n", bus ? "unexpected argument" : "--bus is required");
        plant_usage(stderr);
        return CLI_EXIT_USAGE;
    }
    /* The plant as run_open() builds it, so that the same seed gives the same machine. */
    settings_t *s = &cfg.settings;
    /* One DEM thread unless told: the paced firmware needs a core of its own
     * (on two cores, the other one), and a DEM thread that waits at every pass
     * for a core the firmware holds costs the plant its tick. */
    if (!s->hp_set[HPARAM_DEM_THREADS])
        s->hp.v[HPARAM_DEM_THREADS] = 1;
    static plant_config_t plant_cfg;
    plant_node_config_t node_cfg;
    if (run_machine_config(&cfg, &plant_cfg, &node_cfg, err, sizeof err) != 0) {
        fprintf(stderr, "tensile plant: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    specimen_t *specimen = run_specimen_create(&cfg, err, sizeof err);
    if (specimen == NULL) {
        fprintf(stderr, "tensile plant: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    const char *who = "plant";
    paced_rt_t rt = { 0 };
    if (realtime)
        paced_rt_enter(&rt, 70); /* it must answer each SYNC within the tick; the probe runs so too */

    /* The probe: the same specimen again (same seed), thrown away after, so the
     * test's own plant starts from rest as in the lockstep run. */
    int64_t period_ns = (int64_t)(1e9 / rate_hz);
    plant_probe_t probe;
    {
        specimen_t *copy = run_specimen_create(&cfg, err, sizeof err);
        static plant_t probe_plant;
        plant_init(&probe_plant, &plant_cfg, copy);
        double v = s->fw[PARAM_SPEED_UM_PER_MIN] * 1e-6 / 60.0; /* the pull's speed, m/s */
        plant_probe_run(&probe, &probe_plant, v, period_ns, realtime && rt.fifo);
        if (copy)
            copy->ops->destroy(copy);
    }
    const char *name = cfg.specimen[0] ? cfg.specimen : specimen_default_name;
    bool dem = strncmp(name, "dem", 3) == 0;
    printf("%s: tick_budget %" PRId64 " us (%s)\n", who, period_ns / 1000,
           stepped ? "firmware --stepped: no deadline" : "the firmware's tick");
    printf("%s: probe_steps %u (a copy of the specimen pulled at the test speed, before the test)\n", who,
           probe.steps);
    printf("%s: probe_step_p50 %" PRId64 " us\n%s: probe_step_p99 %" PRId64 " us\n%s: probe_step_max %" PRId64
           " us\n%s: probe_step_cpu_p50 %" PRId64 " us\n",
           who, probe.wall.p50_us, who, probe.wall.p99_us, who, probe.wall.max_us, who, probe.cpu.p50_us);
    printf("%s: probe_verdict %s (median step %" PRId64 " %% of the tick, %s)\n", who,
           plant_probe_verdict_name(probe.verdict), probe.budget_us ? probe.wall.p50_us * 100 / probe.budget_us : 0,
           probe.fifo ? "SCHED_FIFO" : "ordinary scheduler");
    fflush(stdout);
    if (probe.verdict != PLANT_PROBE_FITS) {
        const char *why = probe.verdict == PLANT_PROBE_TIGHT
                              ? probe.fifo ? "it fits with little room; a stall of the host will leave it behind for a while"
                                           : "it fits, but on the ordinary scheduler any other process may hold the "
                                             "core for milliseconds and leave it behind"
                          : stepped ? "slower than real time (fine: the firmware waits)"
                          : probe.fifo ? "it cannot keep up, the test would fall behind and fault"
                                       : "on the ordinary scheduler a step must take under half the tick to catch up "
                                         "after the stalls other processes cause; the test would fall behind and fault";
        fprintf(stderr, "tensile plant: a step of this specimen takes %" PRId64 " us (p99 %" PRId64
                        " us) of the %" PRId64 " us tick: %s\n",
                probe.wall.p50_us, probe.wall.p99_us, probe.budget_us, why);
        if (!stepped)
            plant_advice(stderr, &probe, &rt, realtime, dem);
        if (probe.verdict == PLANT_PROBE_TOO_SLOW && !stepped) {
            fprintf(stderr, "tensile plant: not started\n");
            if (realtime)
                paced_rt_leave(&rt);
            specimen->ops->destroy(specimen);
            return CLI_EXIT_TEST_FAILED;
        }
    }

    static can_link_t link;
    if (open_bus("plant", &link, bus) != 0) {
        if (realtime)
            paced_rt_leave(&rt);
        specimen->ops->destroy(specimen);
        return CLI_EXIT_USAGE;
    }
    static plant_port_t pp;
    memset(&pp, 0, sizeof pp);
    pp.bus = link.port;
    pp.port = (can_port_t){ .ops = &plant_port_ops, .backend = &pp, .name = link.port->name };
    plant_timing_init(&pp.timing, period_ns, stepped);
    static plant_t plant;
    static plant_node_t node;
    plant_init(&plant, &plant_cfg, specimen);
    plant_node_init(&node, &pp.port, &plant, &node_cfg);
    cli_catch_stop_signals();

    /* The machine does not stop when its controller does (killed, reset, off
     * the bus): once SYNCs have been missing for 20 ticks and 250 ms at least,
     * the plant steps on its own, a tick per period of wall time since the
     * last SYNC, so the drive's watchdog stops the crosshead as a real one
     * would, 3 ms of machine time after the last command. The wait only
     * delays that in wall time, and it must outlast any stall of a loaded
     * machine: stepping on while the controller lives trips the watchdog.
     * (Not --stepped: there time is the firmware's alone.) */
    const int64_t silence_ns = 20 * period_ns > 250000000 ? 20 * period_ns : 250000000;
    int64_t last_sync_ns = 0, next_own_step_ns = 0;
    while (!cli_stop_signal()) {
        bool silent = !stepped && last_sync_ns != 0 && paced_now_ns() - last_sync_ns > silence_ns;
        can_wait(link.port, silent ? (uint32_t)(period_ns / 1000) : 100000U);
        if (plant_node_process(&node) > 0) {
            last_sync_ns = paced_now_ns();
            next_own_step_ns = 0;
        }
        int64_t now = paced_now_ns();
        if (!stepped && last_sync_ns != 0 && now - last_sync_ns > silence_ns) {
            if (next_own_step_ns == 0)
                next_own_step_ns = last_sync_ns + period_ns;
            for (; next_own_step_ns <= now; next_own_step_ns += period_ns)
                plant_node_advance(&node);
        }
        if (last_sync_ns != 0 && now - last_sync_ns > (int64_t)(idle_exit_s * 1e9))
            break;
    }
    if (realtime)
        paced_rt_leave(&rt);
    const plant_node_stats_t *ns = plant_node_stats(&node);
    if (realtime)
        print_rt(who, &rt);
    printf("%s: syncs %u\n%s: sensor_tx %u\n%s: drive_cmds %u\n%s: malformed %u\n", who, ns->syncs, who,
           ns->sensor_tx, who, ns->drive_cmds, who, ns->malformed);
    printf("%s: sync_counter_gaps %u\n%s: drive_seq_gaps %u\n%s: tx_errors %u\n", who, ns->sync_counter_gaps,
           who, ns->drive_seq_gaps, who, ns->tx_errors);
    printf("%s: ticks_without_sync %u (the machine stepping on its own: its controller silent)\n", who,
           ns->ticks_without_sync);
    /* The ground truth at the end: where the crosshead stands, whether it moves. */
    const plant_truth_t *truth = plant_truth(&plant);
    printf("%s: crosshead_position %.6f mm\n%s: crosshead_velocity %.6f mm/s\n%s: drive_enabled %d\n", who,
           truth->position_m * 1e3, who, truth->velocity_m_per_s * 1e3, who, truth->drive_enabled);
    /* The tick kept (or not): the plant's own time per step against the budget. */
    const plant_timing_t *t = &pp.timing;
    paced_summary_t step, answer;
    paced_hist_summary(&t->step, &step);
    paced_hist_summary(&t->answer, &answer);
    printf("%s: step_time_p50 %" PRId64 " us\n%s: step_time_p99 %" PRId64 " us\n%s: step_time_max %" PRId64
           " us\n",
           who, step.p50_us, who, step.p99_us, who, step.max_us);
    printf("%s: step_overruns %" PRIu64 " (steps over the %" PRId64 " us tick)\n", who, t->overruns,
           t->period_ns / 1000);
    printf("%s: answer_p99 %" PRId64 " us\n%s: answer_max %" PRId64 " us\n", who, answer.p99_us, who,
           answer.max_us);
    printf("%s: answers_late %" PRIu64 " (a tick or more after their SYNC came)\n", who, t->late);
    printf("%s: syncs_queued %" PRIu64 " (came while the plant was still on an earlier one)\n", who, t->queued);
    printf("%s: behind_max %.1f ticks%s\n", who, t->period_ns ? (double)t->behind_max_ns / (double)t->period_ns : 0.0,
           t->stepped ? " (stepped: the firmware waits for each answer)" : "");
    print_port_stats(who, &link);
    can_close(&link);
    specimen->ops->destroy(specimen);
    return CLI_EXIT_OK;
}

/* ---- the console -------------------------------------------------------------- */
/* The console's port with a CAN log on it: what it receives and what it
 * sends, on the wall clock. The console itself is the node `tensile run` has. */
typedef struct {
    can_port_t port;
    can_port_t *bus;
    FILE *log;
    const char *iface;
} log_port_t;

static uint64_t realtime_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000U + (uint64_t)ts.tv_nsec / 1000U;
}

static can_status_t log_send(can_port_t *port, const struct can_frame *f)
{
    log_port_t *lp = port->backend;
    can_status_t st = can_send(lp->bus, f);
    if (st == CAN_OK)
        canlog_write(lp->log, realtime_us(), lp->iface, f);
    return st;
}

static can_status_t log_recv(can_port_t *port, struct can_frame *f)
{
    log_port_t *lp = port->backend;
    can_status_t st = can_recv(lp->bus, f);
    if (st == CAN_OK)
        canlog_write(lp->log, realtime_us(), lp->iface, f);
    return st;
}

static const can_port_ops_t log_port_ops = { .send = log_send, .recv = log_recv, .wait = NULL };

/* A console's settings completed (cli_operator.h): the same checks and
 * calibration as run_open() (the host knows its load cell), the separate
 * processes' sensor timeout, the telemetry decimated until the traffic fits
 * half the bus. */
static int console_complete_settings(run_config_t *cfg, double bitrate, char *err, size_t err_len)
{
    settings_t *s = &cfg->settings;
    static plant_config_t plant_cfg;
    plant_node_config_t node_cfg;
    if (run_machine_config(cfg, &plant_cfg, &node_cfg, err, err_len) != 0)
        return -1;
    /* Separate processes: the sensor timeout the firmware boots with here,
     * unless the user chose one (the console downloads every parameter). */
    if (!s->fw_set[PARAM_SENSOR_TIMEOUT_MS])
        s->fw[PARAM_SENSOR_TIMEOUT_MS] = NODES_SENSOR_TIMEOUT_MS;
    busload_machine_cfg_t bc;
    busload_machine_defaults(&bc);
    bc.telemetry_period_ms = (uint32_t)s->fw[PARAM_TELEMETRY_PERIOD_MS];
    bc.plant_heartbeat_ms = (uint32_t)s->hp.v[HPARAM_PLANT_HEARTBEAT_MS];
    uint32_t fit = busload_fit_telemetry_ms(&bc, (uint32_t)bitrate, BUSLOAD_LIMIT_PPM,
                                            (uint32_t)param_table[PARAM_TELEMETRY_PERIOD_MS].max);
    if (fit == 0) {
        snprintf(err, err_len, "the machine's traffic does not fit half of a %.0f bit/s bus", bitrate);
        return -1;
    }
    s->fw[PARAM_TELEMETRY_PERIOD_MS] = (int32_t)fit;
    return 0;
}

static void console_usage(FILE *out)
{
    fprintf(out,
            "usage: tensile console --bus NAME [--out DIR] [--seed N] [--specimen NAME]\n"
            "                       [--method FILE] [--set KEY=VALUE]... [--max-time S] [--wait S]\n"
            "                       [--bitrate BPS] [--rx-loss PCT] [--no-plot] [--quiet]\n"
            "                       [--interactive | --batch]\n\n"
            "The operator's node on a real bus: waits for the controller, downloads the\n"
            "parameters by SDO, starts the test, records it and writes into DIR (default\n"
            "out) what `tensile run` writes: curve.csv, results.csv, report.txt and can.log\n"
            "(the frames this node saw and sent, wall-clock time). Before it starts, the\n"
            "traffic's bus load at --bitrate (default 1000000) is computed and printed; the\n"
            "telemetry is decimated where it would take more than half the bus.\n\n"
            "  --max-time S   give up after S seconds of machine time (default 3600)\n"
            "  --wait S       give up when the bus is silent, or the controller has not seen\n"
            "                 its plant, for S seconds (default 10)\n"
            "  --rx-loss PCT  drop PCT %% of the good frames received (udp only: soaks, tests)\n"
            "  --no-plot      no report.pdf and plot.png (the report's gnuplot page)\n"
            "  --interactive  the operator's terminal (the default when stdin and stdout are\n"
            "                 terminals): attach to a running machine, jog, tare, start, stop,\n"
            "                 get/set parameters, load a method (docs/console.md); each test\n"
            "                 into DIR, the next ones into DIR-2, DIR-3 ...\n"
            "  --batch        the batch node even on a terminal\n"
            "exit status: 0 completed, 1 fault or no break, 2 bad usage or input, 3 output error,\n"
            "128 + N stopped by signal N (the crosshead stopped, the files whole)\n");
}

int cli_console(int argc, char **argv)
{
    static const struct option options[] = {
        { "bus", required_argument, NULL, 'b' },      { "out", required_argument, NULL, 'o' },
        { "seed", required_argument, NULL, 's' },     { "specimen", required_argument, NULL, 'p' },
        { "set", required_argument, NULL, 'S' },      { "max-time", required_argument, NULL, 'm' },
        { "wait", required_argument, NULL, 'w' },     { "bitrate", required_argument, NULL, 'B' },
        { "quiet", no_argument, NULL, 'q' },          { "help", no_argument, NULL, 'h' },
        { "rx-loss", required_argument, NULL, 'L' },  { "no-plot", no_argument, NULL, 'n' },
        { "interactive", no_argument, NULL, 'I' },    { "batch", no_argument, NULL, 'A' },
        CLI_OPTION_METHOD,
        { 0, 0, 0, 0 },
    };
    /* Interactive on a terminal, or as told; decided before the options are
     * read, since the interactive session takes --method last (its `load`
     * replaces it; a --set keeps its value either way: method.h). */
    bool interactive = isatty(0) && isatty(1);
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--interactive") == 0)
            interactive = true;
        else if (strcmp(argv[i], "--batch") == 0)
            interactive = false;
    }
    const char *method = NULL;
    static run_config_t cfg;
    run_config_defaults(&cfg);
    const char *bus = NULL, *out_dir = "out";
    double wait_s = 10.0, bitrate = 1e6;
    bool quiet = false, want_plot = true;
    char err[512];
    int opt;
    optind = 0; /* glibc: 0 resets getopt's state too (1 keeps its place inside an old argv's -abc) */
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "b:o:s:p:S:M:m:w:B:qh", options, NULL)) != -1) {
        if (opt == 'I' || opt == 'A')
            continue; /* read above */
        if (opt == CLI_OPT_METHOD && interactive) {
            if (method) {
                fprintf(stderr, "tensile console: --method %s: one method at a time (%s is given already)\n", optarg,
                        method);
                return CLI_EXIT_USAGE;
            }
            method = optarg;
            continue;
        }
        int shared = cli_test_option("console", opt, optarg, &cfg);
        if (shared < 0)
            return CLI_EXIT_USAGE;
        if (shared > 0)
            continue;
        switch (opt) {
        case 'b': bus = optarg; break;
        case 'L':
            if (!parse_rx_loss("console", optarg))
                return CLI_EXIT_USAGE;
            break;
        case 'o':
            if (!cli_out_dir("console", optarg, &out_dir))
                return CLI_EXIT_USAGE;
            break;
        case 'w':
            if (!cli_parse_number("console", "--wait", optarg, 0.01, 1e6, &wait_s))
                return CLI_EXIT_USAGE;
            break;
        case 'B':
            if (!cli_parse_number("console", "--bitrate", optarg, 10000.0, 1e6, &bitrate))
                return CLI_EXIT_USAGE;
            break;
        case 'q': quiet = true; break;
        case 'n': want_plot = false; break;
        case 'h': console_usage(stdout); return CLI_EXIT_OK;
        default:
            return cli_bad_option("console", argv, console_usage);
        }
    }
    if (bus == NULL || optind < argc) {
        fprintf(stderr, "tensile console: %s\n", bus ? "unexpected argument" : "--bus is required");
        console_usage(stderr);
        return CLI_EXIT_USAGE;
    }
    if (interactive) { /* an operator's terminal (docs/console.md) */
        if (!isatty(0)) {
            fprintf(stderr, "tensile console: --interactive wants a terminal on stdin (--batch, or leave it out, "
                            "for the batch node)\n");
            return CLI_EXIT_USAGE;
        }
        static can_link_t link;
        if (open_bus("console", &link, bus) != 0)
            return CLI_EXIT_USAGE;
        cli_operator_args_t oa = { .base = &cfg, .method = method, .complete = console_complete_settings,
                                   .link = &link, .bus = bus, .out_dir = out_dir, .bitrate = bitrate,
                                   .wait_s = wait_s, .want_plot = want_plot };
        int rc = cli_operator(&oa);
        print_port_stats("console", &link);
        can_close(&link);
        return rc;
    }
    settings_t *s = &cfg.settings;
    uint32_t asked_ms = (uint32_t)s->fw[PARAM_TELEMETRY_PERIOD_MS];
    if (console_complete_settings(&cfg, bitrate, err, sizeof err) != 0) {
        fprintf(stderr, "tensile console: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    busload_machine_cfg_t bc;
    busload_machine_defaults(&bc);
    bc.telemetry_period_ms = (uint32_t)s->fw[PARAM_TELEMETRY_PERIOD_MS];
    bc.plant_heartbeat_ms = (uint32_t)s->hp.v[HPARAM_PLANT_HEARTBEAT_MS];
    if (bc.telemetry_period_ms != asked_ms)
        fprintf(stderr, "tensile console: telemetry decimated from every %u ms to every %u ms to fit %.0f bit/s\n",
                asked_ms, bc.telemetry_period_ms, bitrate);
    busload_t bl;
    busload_machine(&bl, &bc);
    if (!quiet)
        fprintf(stderr, "tensile console: bus load %.1f %% of %.0f bit/s (telemetry every %u ms)\n",
                busload_ppm(&bl, (uint32_t)bitrate) / 1e4, bitrate, bc.telemetry_period_ms);

    static can_link_t link;
    if (open_bus("console", &link, bus) != 0)
        return CLI_EXIT_USAGE;
    static run_output_t files;
    if (run_output_open(&files, out_dir, s) != 0 || (want_plot && run_output_open_page(&files, out_dir) != 0)) {
        int saved = errno;
        run_output_discard(&files);
        fprintf(stderr, "tensile console: cannot write into %s: %s\n", out_dir, strerror(saved));
        can_close(&link);
        return CLI_EXIT_IO;
    }
    static log_port_t lp;
    lp = (log_port_t){ .bus = link.port, .log = run_output_log(&files),
                       .iface = link.spec.kind == CAN_LINK_SOCKETCAN ? link.spec.ifname : "vcan0" };
    lp.port = (can_port_t){ .ops = &log_port_ops, .backend = &lp, .name = link.port->name };
    console_events_t events = { .sample = run_output_sample, .ctx = &files };
    static console_t c;
    console_init(&c, &lp.port, s->fw, &events);
    /* A plant process may start after this one: wait for it as long as for
     * a silent bus (syncs are the controller's milliseconds). */
    console_set_plant_wait(&c, (uint32_t)(wait_s * 1e3));
    console_set_heartbeat(&c, (uint32_t)s->hp.v[HPARAM_HOST_HEARTBEAT_MS]);
    cli_catch_stop_signals();

    int64_t last_frame_ns = paced_now_ns();
    const char *gave_up = NULL;
    while (!console_finished(&c)) {
        if (cli_stop_signal()) {
            /* The operator's stop: the crosshead first, then 0.2 s of the
             * bus on record (the stop itself), then whole files. */
            console_abort(&c, "interrupted by a signal: crosshead stopped, the data up to here kept");
            for (int64_t until = paced_now_ns() + 200000000; paced_now_ns() < until;) {
                can_wait(link.port, 20000U);
                console_process(&c);
                /* A lost frame must not leave the crosshead going: STOP again
                 * until STATUS says it has stopped (STOP in HOLD is harmless). */
                if (c.have_status && c.status.state != PROTO_STATE_HOLD && c.status.state != PROTO_STATE_IDLE &&
                    c.status.state != PROTO_STATE_FAULT)
                    console_stop(&c);
            }
            break;
        }
        can_wait(link.port, 50000U);
        uint32_t frames = c.stats.frames;
        console_process(&c);
        int64_t now = paced_now_ns();
        if (c.stats.frames != frames)
            last_frame_ns = now;
        if (now - last_frame_ns > (int64_t)(wait_s * 1e9)) {
            gave_up = "the bus has been silent for --wait seconds (is the firmware running?)";
            break;
        }
        if (c.syncs * 1e-3 > cfg.max_time_s) {
            console_stop(&c);
            gave_up = "machine time ran out (--max-time)";
            break;
        }
    }
    const char *specimen = cfg.specimen[0] ? cfg.specimen : specimen_default_name;
    double machine_s = c.syncs * 1e-3;
    int rc = CLI_EXIT_OK;
    if (run_output_finish(&files, &c, s, specimen, (unsigned long long)cfg.seed, machine_s, NULL) != 0) {
        fprintf(stderr, "tensile console: writing into %s failed: %s\n", out_dir, strerror(errno));
        rc = CLI_EXIT_IO;
    }
    if (rc == CLI_EXIT_OK && want_plot) { /* report.pdf and plot.png, as tensile run draws them */
        report_page_render_t drawn = report_page_render(out_dir);
        if (drawn != REPORT_PAGE_RENDERED && !quiet)
            fprintf(stderr, "tensile console: %s\n", report_page_render_text(drawn));
    }
    if (!quiet)
        results_write_report(stdout, &c, s, specimen, (unsigned long long)cfg.seed, machine_s, NULL);
    const char *who = "console";
    printf("%s: samples %u\n%s: telemetry_lost %u samples\n%s: motion_lost %u\n%s: malformed %u\n", who,
           c.stats.samples, who, c.stats.telemetry_lost, who, c.stats.motion_lost, who, c.stats.malformed);
    print_port_stats(who, &link);
    if (rc == CLI_EXIT_OK && c.phase != CONSOLE_DONE) {
        fprintf(stderr, "tensile console: test not completed: %s\n",
                gave_up ? gave_up : c.phase == CONSOLE_FAILED ? c.error : "unknown");
        rc = cli_stop_signal() ? CLI_EXIT_SIGNAL + cli_stop_signal() : CLI_EXIT_TEST_FAILED;
    }
    can_close(&link);
    return rc;
}

/* cli_operator.c - `tensile console` on a terminal: the session (operator.h) on a screen (screen.h).
 *
 * The wiring only: the bus port with a CAN log that writes while a test is
 * recorded, the files of each test (run_output.h, as the batch console
 * writes them), method files for `load`, the keyboard and the picture ten
 * times a second. The rules of the session are in host/console/operator.c. */
#include "cli_operator.h"
#include <errno.h>                          /* errno */
#include <stdio.h>                          /* fprintf, snprintf */
#include <string.h>                         /* strerror */
#include <sys/ioctl.h>                      /* ioctl, TIOCGWINSZ */
#include <time.h>                           /* clock_gettime */
#include <unistd.h>                         /* read */
#include "cli.h"                            /* CLI_EXIT_* */
#include "cli_options.h"                    /* cli_catch_stop_signals, cli_stop_signal */
#include "host/common/method.h"             /* method_load */
#include "host/common/paced.h"              /* paced_now_ns */
#include "host/console/canlog.h"            /* canlog_write */
#include "host/console/operator.h"          /* op_t */
#include "host/console/report_page.h"       /* report_page_render */
#include "host/console/run_output.h"        /* run_output_* */
#include "host/console/screen.h"            /* screen_* */
#include "host/specimen/specimen_factory.h" /* specimen_default_name */

#define REDRAW_MS 100
/* After a stop signal in a test: how long the record may take to end. */
#define SIGNAL_STOP_MS 3000

/* The session's port: the bus, and while a test is recorded its can.log. */
typedef struct {
    can_port_t port;
    can_port_t *bus;
    FILE *log; /* NULL between tests */
    const char *iface;
} rec_port_t;

static uint64_t realtime_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000U + (uint64_t)ts.tv_nsec / 1000U;
}

static can_status_t rec_send(can_port_t *port, const struct can_frame *f)
{
    rec_port_t *rp = port->backend;
    can_status_t st = can_send(rp->bus, f);
    if (st == CAN_OK && rp->log)
        canlog_write(rp->log, realtime_us(), rp->iface, f);
    return st;
}

static can_status_t rec_recv(can_port_t *port, struct can_frame *f)
{
    rec_port_t *rp = port->backend;
    can_status_t st = can_recv(rp->bus, f);
    if (st == CAN_OK && rp->log)
        canlog_write(rp->log, realtime_us(), rp->iface, f);
    return st;
}

static const can_port_ops_t rec_port_ops = { .send = rec_send, .recv = rec_recv, .wait = NULL };

/* What the hooks need. */
typedef struct {
    const cli_operator_args_t *args;
    rec_port_t rp;
    run_output_t files;
    char dir[1100]; /* this test's directory */
    bool files_open;
    unsigned tests; /* tests whose files were opened */
} session_t;

static int hook_begin(void *ctx, const settings_t *s, char *err, size_t err_len)
{
    session_t *ss = ctx;
    unsigned test = ss->tests + 1;
    if (test == 1)
        snprintf(ss->dir, sizeof ss->dir, "%s", ss->args->out_dir);
    else
        snprintf(ss->dir, sizeof ss->dir, "%s-%u", ss->args->out_dir, test);
    if (run_output_open(&ss->files, ss->dir, s) != 0 ||
        (ss->args->want_plot && run_output_open_page(&ss->files, ss->dir) != 0)) {
        int saved = errno;
        run_output_discard(&ss->files);
        snprintf(err, err_len, "cannot write into %s: %s", ss->dir, strerror(saved));
        return -1;
    }
    ss->tests = test;
    ss->files_open = true;
    ss->rp.log = run_output_log(&ss->files);
    return 0;
}

static void hook_sample(void *ctx, const console_sample_t *sample)
{
    session_t *ss = ctx;
    run_output_sample(&ss->files, sample);
}

static void hook_end(void *ctx, const console_t *rec, const settings_t *s, char *note, size_t note_len)
{
    session_t *ss = ctx;
    const run_config_t *base = ss->args->base;
    ss->rp.log = NULL; /* the log is committed with the others */
    ss->files_open = false;
    const char *specimen = base->specimen[0] ? base->specimen : specimen_default_name;
    if (run_output_finish(&ss->files, rec, s, specimen, (unsigned long long)base->seed, rec->syncs * 1e-3, NULL) !=
        0) {
        snprintf(note, note_len, "writing into %s failed: %s", ss->dir, strerror(errno));
        return;
    }
    if (ss->args->want_plot) {
        report_page_render_t drawn = report_page_render(ss->dir);
        if (drawn != REPORT_PAGE_RENDERED) {
            snprintf(note, note_len, "files in %s (%s)", ss->dir, report_page_render_text(drawn));
            return;
        }
    }
    snprintf(note, note_len, "files in %s", ss->dir);
}

static int hook_load(void *ctx, const char *path, settings_t *out, char *err, size_t err_len)
{
    session_t *ss = ctx;
    static run_config_t cfg;
    cfg = *ss->args->base;
    if (method_load(&cfg.settings, path, err, err_len) != 0)
        return -1;
    if (ss->args->complete(&cfg, ss->args->bitrate, err, err_len) != 0)
        return -1;
    *out = cfg.settings;
    return 0;
}

static int64_t now_ms(void)
{
    return paced_now_ns() / 1000000;
}

int cli_operator(const cli_operator_args_t *a)
{
    static run_config_t cfg;
    char err[1024];
    cfg = *a->base;
    if (a->method && method_load(&cfg.settings, a->method, err, sizeof err) != 0) {
        fprintf(stderr, "tensile console: --method %s\n", err);
        return CLI_EXIT_USAGE;
    }
    if (a->complete(&cfg, a->bitrate, err, sizeof err) != 0) {
        fprintf(stderr, "tensile console: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    static session_t ss;
    ss = (session_t){ .args = a };
    ss.rp = (rec_port_t){ .bus = a->link->port, .log = NULL,
                          .iface = a->link->spec.kind == CAN_LINK_SOCKETCAN ? a->link->spec.ifname : "vcan0" };
    ss.rp.port = (can_port_t){ .ops = &rec_port_ops, .backend = &ss.rp, .name = a->link->port->name };
    op_hooks_t hooks = { hook_begin, hook_sample, hook_end, hook_load, &ss };
    static op_t op;
    op_init(&op, &ss.rp.port, &cfg.settings, &hooks);
    op_set_heartbeat(&op, (uint32_t)cfg.settings.hp.v[HPARAM_HOST_HEARTBEAT_MS]);
    op_set_plant_wait(&op, (uint32_t)(a->wait_s * 1e3));
    if (!screen_enter(0, stdout)) {
        fprintf(stderr, "tensile console: cannot set the terminal up for keys: %s\n", strerror(errno));
        return CLI_EXIT_USAGE;
    }
    cli_catch_stop_signals();
    static screen_input_t in;
    static char picture[16384];
    char cmd[SCREEN_INPUT_MAX + 1];
    int64_t drawn_ms = 0, signal_ms = 0;
    while (!op.quit) {
        if (cli_stop_signal() && signal_ms == 0) {
            /* Ctrl-C, SIGTERM, a closed terminal: stop what moves, let the
             * test's record end (its files whole), then leave. */
            signal_ms = now_ms();
            op_command(&op, "stop");
        }
        if (signal_ms != 0 && (!op.recording || now_ms() - signal_ms > SIGNAL_STOP_MS))
            break;
        can_wait(a->link->port, 20000U);
        unsigned char keys[64];
        ssize_t got = read(0, keys, sizeof keys);
        for (ssize_t i = 0; i < got; i++)
            if (screen_input_byte(&in, keys[i], cmd, sizeof cmd))
                op_command(&op, cmd);
        op_process(&op, now_ms());
        if (now_ms() - drawn_ms >= REDRAW_MS) {
            struct winsize ws;
            int cols = ioctl(1, TIOCGWINSZ, &ws) == 0 ? ws.ws_col : 80;
            screen_view_t view = { a->bus, a->out_dir, in.line, cols };
            int prompt = screen_render(&op, &view, picture, sizeof picture);
            screen_draw(stdout, picture, prompt, in.len);
            drawn_ms = now_ms();
        }
    }
    if (op.recording) { /* a signal while the record would not end: what there is */
        char note[256];
        hook_end(&ss, &op.rec, &op.settings, note, sizeof note);
    }
    screen_leave(0, stdout);
    /* What the session did, where the shell can see it (and a test read it). */
    for (int i = OP_LOG_LINES - 1; i >= 0; i--)
        if (op_log_line(&op, (uint32_t)i)[0])
            printf("console: %s\n", op_log_line(&op, (uint32_t)i));
    printf("console: tests %u\nconsole: frames %u\nconsole: telemetry_lost %u samples\nconsole: emcys %u\n"
           "console: refusals %u\nconsole: malformed %u\n",
           op.tests, op.frames, op.telemetry_lost, op.emcys, op.refusals, op.malformed);
    return cli_stop_signal() ? CLI_EXIT_SIGNAL + cli_stop_signal() : CLI_EXIT_OK;
}

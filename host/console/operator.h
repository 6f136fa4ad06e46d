/* operator.h - an operator's interactive session with a running machine (docs/console.md).
 *
 * The session is node 3 on the bus, as the batch console is, but it does not
 * run one test and leave: it joins a machine that may have been running for
 * hours (the controller's state comes from STATUS, never from a boot-up it
 * may not hear), sends the console's heartbeat, follows the telemetry, and
 * carries out what the operator types: start, stop, return, tare, jog, clear
 * a fault, read and write any controller parameter by SDO, load a test
 * method. A test it starts is recorded by a batch console (console.h) fed
 * the same frames: the same downloads before START, the same samples, the
 * same files (the hooks below write them), so a test from the keyboard and a
 * test from `tensile run` leave the same record.
 *
 * No terminal in here: op_command() takes a typed line, op_feed() a frame,
 * op_process() the time; the screen (screen.h) reads the struct. That keeps
 * every rule of the session testable on an in-process bus. Bad input (an
 * unknown command, a bad value, a command that does not fit now) is answered
 * in the session's log and sends nothing. */
#ifndef OPERATOR_H
#define OPERATOR_H

#include <stdbool.h>              /* bool */
#include <stddef.h>               /* size_t */
#include <stdint.h>               /* int64_t, uint32_t */
#include "console.h"              /* console_t, console_sample_t: the recorder */
#include "firmware/params.h"      /* param_id_t */
#include "hal/can_port.h"         /* can_port_t */
#include "host/common/settings.h" /* settings_t */
#include "proto/proto.h"          /* proto_status_t, proto_telem_force_t */

/* What the session cannot do itself: files and method files belong to the
 * command line (host/cli), which knows the output directory and how a
 * machine's settings are completed (calibration, bus budget). */
typedef struct {
    /* A test begins: open its files for settings s. 0, or -1 with why in err
     * (the test is not started, nothing is sent). */
    int (*begin)(void *ctx, const settings_t *s, char *err, size_t err_len);
    /* One curve row (the recorder's sample event). */
    void (*sample)(void *ctx, const console_sample_t *sample);
    /* The test is over (rec finished): write its files; what became of them
     * in note (a sentence: "written into out"). */
    void (*end)(void *ctx, const console_t *rec, const settings_t *s, char *note, size_t note_len);
    /* `load FILE`: the settings a method file gives, completed as at start-up.
     * 0, or -1 with why in err ("FILE:LINE: ..."); out is then untouched. */
    int (*load_method)(void *ctx, const char *path, settings_t *out, char *err, size_t err_len);
    void *ctx;
} op_hooks_t;

typedef enum { OP_SDO_NONE, OP_SDO_GET, OP_SDO_SET } op_sdo_kind_t;

/* The session's log: the answers to commands and what the machine said,
 * newest last. */
#define OP_LOG_LINES 6
#define OP_LOG_WIDTH 200
/* The chart keeps at most this many points of a test: when full, every
 * other one goes and the stride doubles, so a test of any length fits. */
#define OP_CHART_POINTS 1024

typedef struct {
    float extension_mm, force_n;
} op_point_t;

typedef struct {
    can_port_t *port;
    op_hooks_t hooks;
    settings_t settings;       /* what START downloads (method, --set, `set`) */
    uint32_t heartbeat_syncs;  /* the console's heartbeat period; 0 none */
    uint32_t plant_wait_syncs; /* for the recorder: how long START waits for PEER_OK */
    bool booted;               /* boot-up heartbeat sent */
    uint32_t syncs;            /* SYNCs heard: the session's share of machine time */
    int64_t now_ms;            /* the caller's clock at the last op_process() */

    /* the machine as last heard */
    bool have_status;
    proto_status_t status;
    bool have_live;
    double force_n, position_mm, extension_mm; /* the last telemetry pair */
    uint8_t live_state;
    bool force_pending;
    proto_telem_force_t pending;
    bool have_seq;
    uint8_t last_seq;
    uint16_t last_time_ms;
    uint16_t fault_code; /* the last fault's EMCY code (0: none, or reset) */

    /* the bus, as this session saw it */
    uint32_t frames, malformed, telemetry_lost, emcys, refusals;

    /* the test: a batch console fed the same frames */
    bool recording;
    console_t rec;
    uint32_t tests;         /* tests started in this session */
    bool stopping;          /* the operator stopped it: a last moment on record */
    int64_t stop_at_ms;
    bool stop_sent;         /* by the operator's stop: sent again while STATUS says it moves */
    int64_t stop_again_ms;
    bool have_sample;       /* a sample of the (last) test */
    console_sample_t sample;
    double peak_n;          /* peak force of the (last) test */
    op_point_t chart[OP_CHART_POINTS];
    uint32_t chart_n, chart_stride, chart_skip;

    /* the one SDO request of the session's own (get, set) */
    op_sdo_kind_t sdo_kind;
    param_id_t sdo_param;
    int32_t sdo_value;      /* set: the stored value sent */
    int64_t sdo_sent_ms, sdo_first_ms;

    double jog_speed_mm_per_min;
    bool show_help; /* `help`: the screen lists the commands until the next one */
    bool quit;
    char log[OP_LOG_LINES][OP_LOG_WIDTH];
    uint32_t log_n;         /* lines ever logged */
} op_t;

/* s: the settings of the method and the command line, completed (the CLI's
 * load_method makes them the same way). */
void op_init(op_t *op, can_port_t *port, const settings_t *s, const op_hooks_t *hooks);
/* The console's heartbeat every period_syncs SYNCs (boot-up first): the
 * controller watches it while the machine works (host_timeout_ms). */
void op_set_heartbeat(op_t *op, uint32_t period_syncs);
/* How long a START waits for the controller to see its plant (syncs). */
void op_set_plant_wait(op_t *op, uint32_t syncs);
/* One frame heard on the bus. */
void op_feed(op_t *op, const struct can_frame *f);
/* Every frame waiting on the port, then what is due at now_ms (a monotonic
 * clock in ms: SDO timeouts, the end of a test's record). */
void op_process(op_t *op, int64_t now_ms);
/* One typed line: "start", "jog up 10", "set speed_mm_per_min 10", ...
 * (op_help_text lists them). The answer is the newest log line. */
void op_command(op_t *op, const char *line);
/* The newest log line ("" when none), and line i back from it (0 = newest). */
const char *op_log_line(const op_t *op, uint32_t back);
/* The commands, one per line, that `help` shows. */
extern const char op_help_text[];
/* A parameter's stored value in its user unit, as text ("5", "0.1"). */
void op_user_value_text(param_id_t id, int32_t stored, char *buf, size_t n);
/* Stress and strain by curve.csv's definitions (run_output.h) from the
 * session's specimen, strain from the end of the preload (the toe offset, if
 * any, is known only at the break). */
double op_stress_mpa(const op_t *op, double force_n);
double op_strain_pct(const op_t *op, double extension_mm);
/* The words of an SDO abort code ("value too high"), "unknown" when none. */
const char *op_sdo_abort_text(uint32_t code);

#endif /* OPERATOR_H */

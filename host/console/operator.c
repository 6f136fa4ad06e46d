/* operator.c - an operator's interactive session with a running machine (see operator.h). */
#include "operator.h"
#include "console_rx.h"       /* console_rx_decode */
#include <ctype.h>            /* isspace */
#include <math.h>             /* isfinite, fabs, llround */
#include <stdarg.h>           /* va_list */
#include <stdio.h>            /* snprintf, vsnprintf */
#include <stdlib.h>           /* strtod */
#include <string.h>           /* strcmp, strncpy */
#include "proto/proto_text.h" /* proto_*_name, proto_refusal_text */

/* An SDO request of the session's is sent again after SDO_RETRY_MS (a frame
 * lost on a lossy bus; get and set are idempotent) and given up after
 * SDO_TIMEOUT_MS: wall-clock times, as the operator waits in them. */
#define SDO_RETRY_MS 250
#define SDO_TIMEOUT_MS 1500
/* After the operator's stop (or a fault) the record goes on this long, so
 * that the stop itself, the crosshead coming to rest, is in the files. */
#define STOP_RECORD_MS 500
#define DEFAULT_JOG_MM_PER_MIN 10.0

const char op_help_text[] =
    "start              download the method's parameters by SDO, then START (recorded into --out)\n"
    "stop               stop what moves: a jog ends, a test holds (and its record ends); again: hold -> idle\n"
    "return             back to the test's start position\n"
    "tare               zero the force (idle, crosshead at rest)\n"
    "jog up|down [V]    jog at V mm/min (default: the jog speed); jog stop ends it\n"
    "speed V            the jog speed, mm/min\n"
    "clear              clear a fault whose cause is gone\n"
    "get KEY            read a controller parameter by SDO (tensile params lists them)\n"
    "set KEY VALUE      write one by SDO (in the key's unit); START downloads it too from then on\n"
    "load FILE          a test method file (docs/methods.md) for the next start\n"
    "help               this list\n"
    "quit               leave (a test must be stopped first; a jog is stopped)\n";

/* ---- small helpers ---------------------------------------------------------------- */
static void op_log(op_t *op, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void op_log(op_t *op, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(op->log[op->log_n % OP_LOG_LINES], OP_LOG_WIDTH, fmt, ap);
    va_end(ap);
    op->log_n++;
}

const char *op_log_line(const op_t *op, uint32_t back)
{
    if (back >= op->log_n || back >= OP_LOG_LINES)
        return "";
    return op->log[(op->log_n - 1U - back) % OP_LOG_LINES];
}

const char *op_sdo_abort_text(uint32_t code)
{
    switch (code) {
    case PROTO_SDO_ABORT_CS: return "command specifier not valid";
    case PROTO_SDO_ABORT_NO_OBJECT: return "object does not exist";
    case PROTO_SDO_ABORT_NO_SUB: return "sub-index does not exist";
    case PROTO_SDO_ABORT_RANGE_HIGH: return "value too high";
    case PROTO_SDO_ABORT_RANGE_LOW: return "value too low";
    case PROTO_SDO_ABORT_STATE: return "not now: the key changes only between tests";
    case PROTO_SDO_ABORT_READ_ONLY: return "read only";
    default: return "unknown";
    }
}

void op_user_value_text(param_id_t id, int32_t stored, char *buf, size_t n)
{
    snprintf(buf, n, "%.10g", (double)stored / param_table[id].scale);
}

static void send_frame(op_t *op, const struct can_frame *f)
{
    can_send(op->port, f);
}

static void send_cmd(op_t *op, uint8_t command, int32_t argument)
{
    struct can_frame f;
    /* the node id the controller takes commands from (HOST_NODE_ID) is ours */
    proto_host_cmd_t m = { command, argument, (uint8_t)op->settings.fw[PARAM_HOST_NODE_ID] };
    proto_encode_host_cmd(&f, &m);
    send_frame(op, &f);
}

static void send_heartbeat(op_t *op, uint8_t state)
{
    struct can_frame f;
    proto_encode_heartbeat(&f, (uint8_t)op->settings.fw[PARAM_HOST_NODE_ID], &(proto_heartbeat_t){ .state = state });
    send_frame(op, &f);
}

double op_stress_mpa(const op_t *op, double force_n)
{
    double area_mm2 =
        settings_fw_user(&op->settings, PARAM_NECK_WIDTH_UM) * settings_fw_user(&op->settings, PARAM_THICKNESS_UM);
    return force_n / area_mm2;
}

double op_strain_pct(const op_t *op, double extension_mm)
{
    return 100.0 * extension_mm / settings_fw_user(&op->settings, PARAM_GAUGE_LENGTH_UM);
}

/* The session's pending SDO request (sdo_kind, sdo_param, sdo_value), sent
 * now: first, or again after SDO_RETRY_MS. */
static void send_sdo(op_t *op)
{
    struct can_frame f;
    bool get = op->sdo_kind == OP_SDO_GET;
    proto_sdo_t m = { get ? PROTO_SDO_CCS_UPLOAD : PROTO_SDO_CCS_DOWNLOAD, param_table[op->sdo_param].od_index, 0,
                      get ? 0U : (uint32_t)op->sdo_value };
    proto_encode_sdo(&f, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &m);
    send_frame(op, &f);
    op->sdo_sent_ms = op->now_ms;
}

/* ---- set-up --------------------------------------------------------------------- */
void op_init(op_t *op, can_port_t *port, const settings_t *s, const op_hooks_t *hooks)
{
    memset(op, 0, sizeof *op);
    op->port = port;
    op->settings = *s;
    if (hooks)
        op->hooks = *hooks;
    op->plant_wait_syncs = 10000U;
    op->jog_speed_mm_per_min = DEFAULT_JOG_MM_PER_MIN;
    op->chart_stride = 1;
    op->sdo_param = PARAM_COUNT;
}

void op_set_heartbeat(op_t *op, uint32_t period_syncs)
{
    op->heartbeat_syncs = period_syncs;
}

void op_set_plant_wait(op_t *op, uint32_t syncs)
{
    op->plant_wait_syncs = syncs;
}

/* ---- the test's record ------------------------------------------------------------ */
static void chart_add(op_t *op, double extension_mm, double force_n)
{
    if (op->chart_skip++ % op->chart_stride != 0)
        return;
    if (op->chart_n == OP_CHART_POINTS) { /* full: keep every other point, take half as many */
        for (uint32_t i = 0; i < OP_CHART_POINTS / 2; i++)
            op->chart[i] = op->chart[2 * i];
        op->chart_n = OP_CHART_POINTS / 2;
        op->chart_stride *= 2;
    }
    op->chart[op->chart_n++] = (op_point_t){ (float)extension_mm, (float)force_n };
}

static void on_rec_sample(void *ctx, const console_sample_t *s)
{
    op_t *op = ctx;
    op->sample = *s;
    op->have_sample = true;
    if (s->force_n > op->peak_n)
        op->peak_n = s->force_n;
    chart_add(op, s->extension_mm, s->force_n);
    if (op->hooks.sample)
        op->hooks.sample(op->hooks.ctx, s);
}

static void end_test(op_t *op)
{
    char note[256] = "";
    if (op->hooks.end)
        op->hooks.end(op->hooks.ctx, &op->rec, &op->settings, note, sizeof note);
    op->recording = false;
    op->stopping = false;
    if (op->rec.phase == CONSOLE_DONE)
        op_log(op, "test %u completed: peak %.3f N; %s", op->tests, op->peak_n, note);
    else
        op_log(op, "test %u ended: %s; %s", op->tests, op->rec.error, note);
}

/* ---- frames --------------------------------------------------------------------- */
static void on_status(op_t *op, const proto_status_t *m)
{
    op->status = *m;
    op->have_status = true;
}

static void on_telem_force(op_t *op, const proto_telem_force_t *m)
{
    if (op->have_seq) {
        /* A lost sample shows in the 8-bit counter and in the 16-bit sample
         * time alike; a counter that restarts (the controller reconfigured)
         * shows in the counter only, a slower period the controller had
         * before our start in the time only: the smaller of the two. */
        uint32_t by_seq = (uint8_t)(m->seq - op->last_seq - 1U);
        uint32_t period = (uint32_t)op->settings.fw[PARAM_TELEMETRY_PERIOD_MS];
        uint32_t dt = (uint16_t)(m->time_ms - op->last_time_ms);
        uint32_t by_time = (period > 0 && dt >= period) ? dt / period - 1U : 0;
        op->telemetry_lost += by_time < by_seq ? by_time : by_seq;
    }
    op->have_seq = true;
    op->last_seq = m->seq;
    op->last_time_ms = m->time_ms;
    op->pending = *m;
    op->force_pending = true;
}

static void on_telem_motion(op_t *op, const proto_telem_motion_t *m)
{
    if (!op->force_pending)
        return; /* its TELEM_FORCE was lost */
    op->force_pending = false;
    op->have_live = true;
    op->force_n = op->pending.force_mN * 1e-3;
    op->position_mm = m->position_nm * 1e-6;
    op->extension_mm = m->extension_nm * 1e-6;
    op->live_state = op->pending.state;
}

static void on_emcy(op_t *op, uint8_t node, const proto_emcy_t *m)
{
    op->emcys++;
    uint8_t reason = node == PROTO_NODE_CONTROLLER ? proto_emcy_refusal(m->code) : 0;
    if (reason != 0) {
        op->refusals++;
        op_log(op, "the controller refused %s: %s (EMCY 0x%04X %s, in state %s)", proto_cmd_name((uint8_t)m->value),
               proto_refusal_text(reason), m->code, proto_emcy_name(m->code), proto_state_name(m->state));
    } else if (m->code == PROTO_EMCY_NO_ERROR) {
        op->fault_code = 0;
        op_log(op, "%s: error reset (EMCY 0x0000)", node == PROTO_NODE_PLANT ? "plant" : "controller");
    } else {
        op->fault_code = m->code;
        op_log(op, "%s: EMCY 0x%04X %s in state %s (value %ld)", node == PROTO_NODE_PLANT ? "plant" : "controller",
               m->code, proto_emcy_name(m->code), proto_state_name(m->state), (long)m->value);
    }
}

static void on_sdo(op_t *op, const proto_sdo_t *m)
{
    if (op->sdo_kind == OP_SDO_NONE || m->index != param_table[op->sdo_param].od_index)
        return; /* not the answer to our request (the recorder's, another client's) */
    const param_desc_t *d = &param_table[op->sdo_param];
    op_sdo_kind_t kind = op->sdo_kind;
    char value[48];
    if (m->command == PROTO_SDO_ABORT) {
        op->sdo_kind = OP_SDO_NONE;
        op_log(op, "%s %s: SDO abort 0x%08X, %s; nothing changed",
               kind == OP_SDO_GET ? "get" : "set", d->key, (unsigned)m->data, op_sdo_abort_text(m->data));
    } else if (kind == OP_SDO_GET && m->command == PROTO_SDO_SCS_UPLOAD) {
        op->sdo_kind = OP_SDO_NONE;
        op_user_value_text(op->sdo_param, (int32_t)m->data, value, sizeof value);
        op_log(op, "%s = %s %s (object 0x%04X: %ld)", d->key, value, d->unit, d->od_index, (long)(int32_t)m->data);
    } else if (kind == OP_SDO_SET && m->command == PROTO_SDO_SCS_DOWNLOAD) {
        op->sdo_kind = OP_SDO_NONE;
        op->settings.fw[op->sdo_param] = op->sdo_value; /* the next START downloads it too */
        op->settings.fw_set[op->sdo_param] = true;
        op->settings.fw_from_method[op->sdo_param] = false;
        op_user_value_text(op->sdo_param, op->sdo_value, value, sizeof value);
        op_log(op, "set %s = %s %s: the controller took it", d->key, value, d->unit);
    } else {
        op->malformed++; /* an answer of the wrong kind */
    }
}

static void dispatch(op_t *op, const struct can_frame *f)
{
    console_rx_t rx;
    if (console_rx_decode(f, &rx) != PROTO_OK) {
        op->malformed++;
        return;
    }
    switch (rx.kind) {
    case CONSOLE_RX_SYNC:
        op->syncs++;
        if (op->heartbeat_syncs > 0 && op->syncs % op->heartbeat_syncs == 0)
            send_heartbeat(op, PROTO_HB_OPERATIONAL);
        break;
    case CONSOLE_RX_HEARTBEAT:
        if (rx.m.heartbeat.state == PROTO_HB_BOOTUP && op->have_status)
            op_log(op, "the controller booted (a boot-up heartbeat): its parameters are its defaults again");
        break;
    case CONSOLE_RX_SDO: on_sdo(op, &rx.m.sdo); break;
    case CONSOLE_RX_STATUS: on_status(op, &rx.m.status); break;
    case CONSOLE_RX_TELEM_FORCE: on_telem_force(op, &rx.m.force); break;
    case CONSOLE_RX_TELEM_MOTION: on_telem_motion(op, &rx.m.motion); break;
    case CONSOLE_RX_EMCY: on_emcy(op, rx.node, &rx.m.emcy); break;
    case CONSOLE_RX_RESULT: /* the recording console (op->rec) takes the results */
    case CONSOLE_RX_NONE:
        break;
    }
}

void op_feed(op_t *op, const struct can_frame *f)
{
    op->frames++;
    dispatch(op, f);
    if (op->recording)
        console_feed(&op->rec, f);
}

static bool moving(const op_t *op)
{
    switch (op->status.state) {
    case PROTO_STATE_TARE: case PROTO_STATE_PRELOAD: case PROTO_STATE_PULL: case PROTO_STATE_BROKEN:
    case PROTO_STATE_RETURN: case PROTO_STATE_JOG:
        return true;
    default:
        return false;
    }
}

void op_process(op_t *op, int64_t now_ms)
{
    op->now_ms = now_ms;
    if (!op->booted) { /* CiA 301: a node announces itself once */
        op->booted = true;
        if (op->heartbeat_syncs > 0)
            send_heartbeat(op, PROTO_HB_BOOTUP);
    }
    struct can_frame f;
    while (can_recv(op->port, &f) == CAN_OK)
        op_feed(op, &f);
    if (op->sdo_kind != OP_SDO_NONE) {
        const param_desc_t *d = &param_table[op->sdo_param];
        if (now_ms - op->sdo_first_ms > SDO_TIMEOUT_MS) {
            op_log(op, "%s %s: no SDO answer from the controller in %.1f s (is the firmware on this bus?)",
                   op->sdo_kind == OP_SDO_GET ? "get" : "set", d->key, SDO_TIMEOUT_MS * 1e-3);
            op->sdo_kind = OP_SDO_NONE;
        } else if (now_ms - op->sdo_sent_ms >= SDO_RETRY_MS) {
            send_sdo(op);
        }
    }
    if (!op->recording)
        return;
    console_poll(&op->rec);
    if (!console_finished(&op->rec))
        return;
    if (op->rec.phase == CONSOLE_DONE) {
        end_test(op);
        return;
    }
    /* Stopped, faulted or refused: a last moment on record, the crosshead
     * seen at rest; a lost STOP is sent again until STATUS leaves motion. */
    if (!op->stopping) {
        op->stopping = true;
        op->stop_at_ms = now_ms;
    }
    if (op->stop_sent && op->have_status && moving(op) && now_ms - op->stop_at_ms >= SDO_RETRY_MS &&
        now_ms - op->stop_again_ms >= SDO_RETRY_MS) {
        console_stop(&op->rec);
        op->stop_again_ms = now_ms;
    }
    if (now_ms - op->stop_at_ms >= STOP_RECORD_MS)
        end_test(op);
}

/* ---- commands -------------------------------------------------------------------- */
/* Split line into at most max words (in place); the count, or max + 1 when
 * there are more. */
static int split(char *line, char *words[], int max)
{
    int n = 0;
    char *p = line;
    for (;;) {
        while (*p && isspace((unsigned char)*p))
            p++;
        if (!*p)
            return n;
        if (n == max)
            return max + 1;
        words[n++] = p;
        while (*p && !isspace((unsigned char)*p))
            p++;
        if (*p)
            *p++ = '\0';
    }
}

static bool parse_speed(op_t *op, const char *cmd, const char *text, double *out)
{
    char *end;
    double v = strtod(text, &end);
    double max = settings_fw_user(&op->settings, PARAM_MAX_SPEED_UM_PER_MIN);
    if (*text == '\0' || *end != '\0' || !isfinite(v) || v <= 0.0 || v > max) {
        op_log(op, "%s: the speed wants a number of mm/min above 0 and at most %g (max_speed_mm_per_min), got '%s'",
               cmd, max, text);
        return false;
    }
    *out = v;
    return true;
}

static void cmd_start(op_t *op)
{
    char err[512];
    if (op->recording) {
        op_log(op, "start: test %u is running already", op->tests);
        return;
    }
    if (!op->have_status) {
        op_log(op, "start: no STATUS from the controller yet (is the firmware running on this bus?)");
        return;
    }
    if (op->sdo_kind != OP_SDO_NONE) {
        op_log(op, "start: wait for the answer to %s first", op->sdo_kind == OP_SDO_GET ? "get" : "set");
        return;
    }
    if (op->hooks.begin && op->hooks.begin(op->hooks.ctx, &op->settings, err, sizeof err) != 0) {
        op_log(op, "start: %s", err);
        return;
    }
    console_events_t events = { .sample = on_rec_sample, .ctx = op };
    console_init(&op->rec, op->port, op->settings.fw, &events);
    console_set_plant_wait(&op->rec, op->plant_wait_syncs);
    /* The recorder's clock and picture of the machine start where ours are. */
    op->rec.status = op->status;
    op->rec.have_status = op->have_status;
    op->recording = true;
    op->stopping = false;
    op->stop_sent = false;
    op->tests++;
    op->have_sample = false;
    op->peak_n = 0.0;
    op->chart_n = 0;
    op->chart_stride = 1;
    op->chart_skip = 0;
    console_attach(&op->rec);
    op_log(op, "start: test %u: downloading %d parameters by SDO, then START", op->tests, (int)PARAM_COUNT);
}

static void cmd_stop(op_t *op)
{
    if (op->recording && !console_finished(&op->rec)) {
        console_abort(&op->rec, "stopped by the operator");
        op->stop_sent = true;
        op->stopping = true; /* the last moment on record counts from now */
        op->stop_at_ms = op->stop_again_ms = op->now_ms;
        op_log(op, "stop: STOP sent; test %u ends (its record for %.1f s more)", op->tests, STOP_RECORD_MS * 1e-3);
    } else if (op->have_status && op->status.state == PROTO_STATE_JOG) {
        send_cmd(op, PROTO_CMD_JOG, 0);
        op_log(op, "stop: JOG 0 sent (the jog ends)");
    } else {
        send_cmd(op, PROTO_CMD_STOP, 0);
        op_log(op, "stop: STOP sent%s", op->status.state == PROTO_STATE_HOLD ? " (hold -> idle)" : "");
    }
}

static void cmd_jog(op_t *op, char *words[], int n)
{
    if (n < 2 || n > 3) {
        op_log(op, "jog: say jog up [SPEED], jog down [SPEED] or jog stop");
        return;
    }
    if (strcmp(words[1], "stop") == 0 && n == 2) {
        send_cmd(op, PROTO_CMD_JOG, 0);
        op_log(op, "jog stop: JOG 0 sent");
        return;
    }
    int dir = strcmp(words[1], "up") == 0 ? 1 : strcmp(words[1], "down") == 0 ? -1 : 0;
    if (dir == 0) {
        op_log(op, "jog: '%s' is no direction: up, down or stop", words[1]);
        return;
    }
    double speed = op->jog_speed_mm_per_min;
    if (n == 3 && !parse_speed(op, "jog", words[2], &speed))
        return;
    if (op->recording) {
        op_log(op, "jog: test %u is running: stop it first", op->tests);
        return;
    }
    /* mm/min to nm/s: x 1e6 / 60, rounded to the nearest nm/s */
    int32_t v = (int32_t)llround(dir * speed * 1e6 / 60.0);
    send_cmd(op, PROTO_CMD_JOG, v);
    op_log(op, "jog %s: JOG %+ld nm/s sent (%g mm/min)", dir > 0 ? "up" : "down", (long)v, speed);
}

static void send_sdo_request(op_t *op, op_sdo_kind_t kind, param_id_t id, int32_t value)
{
    op->sdo_kind = kind;
    op->sdo_param = id;
    op->sdo_value = value;
    op->sdo_first_ms = op->now_ms;
    send_sdo(op);
}

/* The controller's parameter key names, or why not (logged); PARAM_COUNT. */
static param_id_t controller_key(op_t *op, const char *cmd, const char *key)
{
    param_id_t id = param_find_key(key);
    if (id != PARAM_COUNT)
        return id;
    if (hparam_find(key) != HPARAM_COUNT)
        op_log(op, "%s: %s is the plant's or the specimen's key, not the controller's: it has no SDO object", cmd, key);
    else
        op_log(op, "%s: unknown key '%s' (tensile params lists them)", cmd, key);
    return PARAM_COUNT;
}

static bool sdo_free(op_t *op, const char *cmd)
{
    if (op->sdo_kind != OP_SDO_NONE) {
        op_log(op, "%s: wait for the answer to %s %s first", cmd, op->sdo_kind == OP_SDO_GET ? "get" : "set",
               param_table[op->sdo_param].key);
        return false;
    }
    if (op->recording && op->rec.phase == CONSOLE_CONFIGURE) {
        op_log(op, "%s: wait: the method is being downloaded for the start", cmd);
        return false;
    }
    return true;
}

static void cmd_get(op_t *op, char *words[], int n)
{
    if (n != 2) {
        op_log(op, "get: say get KEY");
        return;
    }
    param_id_t id = controller_key(op, "get", words[1]);
    if (id == PARAM_COUNT || !sdo_free(op, "get"))
        return;
    send_sdo_request(op, OP_SDO_GET, id, 0);
    op_log(op, "get %s: SDO upload of object 0x%04X sent", words[1], param_table[id].od_index);
}

static void cmd_set(op_t *op, char *words[], int n)
{
    if (n != 3) {
        op_log(op, "set: say set KEY VALUE (the value in the key's unit)");
        return;
    }
    param_id_t id = controller_key(op, "set", words[1]);
    if (id == PARAM_COUNT)
        return;
    static settings_t scratch; /* a few kB: not on the stack */
    scratch = op->settings;
    char assignment[256], err[512];
    snprintf(assignment, sizeof assignment, "%s=%s", words[1], words[2]);
    if (settings_assign(&scratch, assignment, err, sizeof err) != 0) {
        op_log(op, "set: %s; nothing sent", err);
        return;
    }
    if (!sdo_free(op, "set"))
        return;
    send_sdo_request(op, OP_SDO_SET, id, scratch.fw[id]);
    op_log(op, "set %s: SDO download of %ld to object 0x%04X sent", words[1], (long)scratch.fw[id],
           param_table[id].od_index);
}

static void cmd_load(op_t *op, char *words[], int n)
{
    if (n != 2) {
        op_log(op, "load: say load FILE (a method file without spaces in its name)");
        return;
    }
    if (op->recording) {
        op_log(op, "load: test %u is running: a method changes between tests", op->tests);
        return;
    }
    if (!op->hooks.load_method) {
        op_log(op, "load: this session cannot read method files");
        return;
    }
    static settings_t loaded;
    char err[1024];
    if (op->hooks.load_method(op->hooks.ctx, words[1], &loaded, err, sizeof err) != 0) {
        op_log(op, "load: %s; the method is unchanged", err);
        return;
    }
    op->settings = loaded;
    op_log(op, "load: %s: speed %g mm/min, preload %g N; the next start downloads it", words[1],
           settings_fw_user(&op->settings, PARAM_SPEED_UM_PER_MIN), settings_fw_user(&op->settings, PARAM_PRELOAD_MN));
}

static bool no_arguments(op_t *op, int n, const char *cmd)
{
    if (n == 1)
        return true;
    op_log(op, "%s takes no argument", cmd);
    return false;
}

void op_command(op_t *op, const char *text)
{
    char line[512];
    char *words[3];
    if (strlen(text) >= sizeof line) {
        op_log(op, "a command line of at most %zu characters, please", sizeof line - 1);
        return;
    }
    strcpy(line, text);
    int n = split(line, words, 3);
    if (n == 0)
        return;
    const char *cmd = words[0];
    op->show_help = false;
    if (n > 3) {
        op_log(op, "%s: too many words (help lists the commands)", cmd);
        return;
    }
    if (strcmp(cmd, "start") == 0) {
        if (no_arguments(op, n, cmd))
            cmd_start(op);
    } else if (strcmp(cmd, "stop") == 0) {
        if (no_arguments(op, n, cmd))
            cmd_stop(op);
    } else if (strcmp(cmd, "return") == 0) {
        if (no_arguments(op, n, cmd)) {
            send_cmd(op, PROTO_CMD_RETURN, 0);
            op_log(op, "return: RETURN sent");
        }
    } else if (strcmp(cmd, "tare") == 0) {
        if (no_arguments(op, n, cmd)) {
            send_cmd(op, PROTO_CMD_TARE, 0);
            op_log(op, "tare: TARE sent");
        }
    } else if (strcmp(cmd, "clear") == 0) {
        if (no_arguments(op, n, cmd)) {
            send_cmd(op, PROTO_CMD_CLEAR_FAULT, 0);
            op_log(op, "clear: CLEAR_FAULT sent");
        }
    } else if (strcmp(cmd, "jog") == 0) {
        cmd_jog(op, words, n);
    } else if (strcmp(cmd, "speed") == 0) {
        double v;
        if (n != 2)
            op_log(op, "speed: say speed V (mm/min)");
        else if (parse_speed(op, "speed", words[1], &v)) {
            op->jog_speed_mm_per_min = v;
            op_log(op, "speed: jog at %g mm/min", v);
        }
    } else if (strcmp(cmd, "get") == 0) {
        cmd_get(op, words, n);
    } else if (strcmp(cmd, "set") == 0) {
        cmd_set(op, words, n);
    } else if (strcmp(cmd, "load") == 0) {
        cmd_load(op, words, n);
    } else if (strcmp(cmd, "help") == 0) {
        op->show_help = true; /* the screen shows op_help_text until the next command */
        op_log(op, "help: the commands are shown in place of the chart until the next command");
    } else if (strcmp(cmd, "quit") == 0 || strcmp(cmd, "exit") == 0) {
        if (!no_arguments(op, n, cmd))
            return;
        if (op->recording) {
            op_log(op, "quit: test %u is running: stop it first", op->tests);
            return;
        }
        if (op->status.state == PROTO_STATE_JOG)
            send_cmd(op, PROTO_CMD_JOG, 0);
        op->quit = true;
        op_log(op, "quit");
    } else {
        op_log(op, "unknown command '%s' (help lists them)", cmd);
    }
}

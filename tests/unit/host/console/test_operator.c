/* test_operator.c - the interactive session (host/console/operator.c) on an in-process bus.
 *
 * The test is the controller: it reads what the session sends (commands, SDO
 * requests, heartbeats) from its own port and answers with the frames the
 * firmware sends (STATUS, telemetry, SDO answers and aborts, EMCYs). Typed
 * commands must become exactly the frames they name, bad ones none at all,
 * and what the controller says must become the values the screen shows. */
#include <setjmp.h>               /* jmp_buf, for cmocka */
#include <stdarg.h>               /* va_list, for cmocka */
#include <stddef.h>               /* size_t, for cmocka */
#include <stdint.h>               /* int32_t */
#include <cmocka.h>               /* test runner and asserts */
#include <stdio.h>                /* snprintf */
#include <string.h>               /* strstr */
#include "firmware/params.h"      /* param_table, PARAM_* */
#include "hal/can_mem.h"          /* the in-process bus */
#include "host/console/operator.h" /* the unit under test */
#include "host/console/screen.h"  /* screen_render, screen_input_byte */
#include "proto/proto.h"          /* codec */
#include "tests/test_util.h"      /* assert_near */

static can_mem_bus_t bus;
static can_port_t *op_port, *controller;
static op_t op;
static settings_t settings;
static int64_t clock_ms;

/* the fake command line's hooks */
static int begins, samples, ends, loads;
static bool begin_fails, load_fails;
static console_sample_t last_sample;
static char end_error[256];

static int hook_begin(void *ctx, const settings_t *s, char *err, size_t err_len)
{
    (void)ctx;
    (void)s;
    begins++;
    if (begin_fails) {
        snprintf(err, err_len, "cannot write into /nowhere: Permission denied");
        return -1;
    }
    return 0;
}

static void hook_sample(void *ctx, const console_sample_t *s)
{
    (void)ctx;
    samples++;
    last_sample = *s;
}

static void hook_end(void *ctx, const console_t *rec, const settings_t *s, char *note, size_t note_len)
{
    (void)ctx;
    (void)s;
    ends++;
    snprintf(end_error, sizeof end_error, "%s", rec->error);
    snprintf(note, note_len, "files in out");
}

static int hook_load(void *ctx, const char *path, settings_t *out, char *err, size_t err_len)
{
    (void)ctx;
    loads++;
    if (load_fails) {
        snprintf(err, err_len, "%s:3: unknown key 'sped_mm_per_min' (tensile params lists them)", path);
        return -1;
    }
    settings_defaults(out);
    out->fw[PARAM_SPEED_UM_PER_MIN] = 2000;
    snprintf(out->method_file, sizeof out->method_file, "%s", path);
    return 0;
}

static void send(const struct can_frame *f)
{
    assert_int_equal(can_send(controller, f), CAN_OK);
}

static void send_status(uint8_t state, uint8_t flags, uint16_t fault, uint32_t tick)
{
    struct can_frame f;
    proto_encode_status(&f, &(proto_status_t){ .state = state, .flags = flags, .fault_code = fault, .tick = tick });
    send(&f);
}

static void send_telemetry(int32_t force_mN, uint16_t time_ms, uint8_t seq, uint8_t state, int32_t pos_nm,
                           int32_t ext_nm)
{
    struct can_frame f;
    proto_encode_telem_force(&f, &(proto_telem_force_t){ force_mN, time_ms, seq, state });
    send(&f);
    proto_encode_telem_motion(&f, &(proto_telem_motion_t){ pos_nm, ext_nm });
    send(&f);
}

static void send_emcy(uint16_t code, uint8_t state, int32_t value)
{
    struct can_frame f;
    proto_encode_emcy(&f, PROTO_NODE_CONTROLLER, &(proto_emcy_t){ code, 0, state, value });
    send(&f);
}

static void send_sdo_answer(uint8_t cs, uint16_t index, uint32_t data)
{
    struct can_frame f;
    proto_encode_sdo(&f, PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER), &(proto_sdo_t){ cs, index, 0, data });
    send(&f);
}

static void process(void)
{
    op_process(&op, clock_ms);
}

/* The next frame the session sent (false when none). */
static bool sent(struct can_frame *f)
{
    return can_recv(controller, f) == CAN_OK;
}

static int sent_count(void)
{
    struct can_frame f;
    int n = 0;
    while (sent(&f))
        n++;
    return n;
}

/* The one HOST_CMD the last command sent. */
static proto_host_cmd_t sent_cmd(void)
{
    struct can_frame f;
    assert_true(sent(&f));
    proto_host_cmd_t m;
    assert_int_equal(proto_decode_host_cmd(&f, &m), PROTO_OK);
    assert_false(sent(&f)); /* and nothing more */
    return m;
}

static proto_sdo_t sent_sdo(void)
{
    struct can_frame f;
    assert_true(sent(&f));
    proto_sdo_t m;
    assert_int_equal(proto_decode_sdo(&f, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &m), PROTO_OK);
    return m;
}

static void assert_log(const char *part)
{
    const char *line = op_log_line(&op, 0);
    if (!strstr(line, part))
        fail_msg("the session's answer \"%s\" lacks \"%s\"", line, part);
}

static int setup(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    op_port = can_mem_port_open(&bus, "console");
    controller = can_mem_port_open(&bus, "controller");
    settings_defaults(&settings);
    op_hooks_t hooks = { hook_begin, hook_sample, hook_end, hook_load, NULL };
    op_init(&op, op_port, &settings, &hooks);
    begins = samples = ends = loads = 0;
    begin_fails = load_fails = false;
    clock_ms = 1000;
    process();
    return 0;
}

/* The machine at rest, its plant seen. */
static void idle_machine(void)
{
    send_status(PROTO_STATE_IDLE, PROTO_FLAG_PEER_OK, 0, 5000);
    process();
}

static void test_commands_become_their_frames(void **state)
{
    (void)state;
    idle_machine();
    op_command(&op, "jog up 6"); /* 6 mm/min = 100 000 nm/s */
    proto_host_cmd_t m = sent_cmd();
    assert_int_equal(m.command, PROTO_CMD_JOG);
    assert_int_equal(m.argument, 100000);
    assert_int_equal(m.source, PROTO_NODE_HOST);
    op_command(&op, "speed 30");
    assert_int_equal(sent_count(), 0);
    op_command(&op, "jog down"); /* at the jog speed: 30 mm/min = 500 000 nm/s */
    m = sent_cmd();
    assert_int_equal(m.command, PROTO_CMD_JOG);
    assert_int_equal(m.argument, -500000);
    /* stop while jogging ends the jog (JOG 0: idle), not a HOLD */
    send_status(PROTO_STATE_JOG, PROTO_FLAG_PEER_OK | PROTO_FLAG_DRIVE_ON, 0, 5100);
    process();
    op_command(&op, "stop");
    m = sent_cmd();
    assert_int_equal(m.command, PROTO_CMD_JOG);
    assert_int_equal(m.argument, 0);
    idle_machine();
    op_command(&op, "stop");
    assert_int_equal(sent_cmd().command, PROTO_CMD_STOP);
    op_command(&op, "  tare ");
    assert_int_equal(sent_cmd().command, PROTO_CMD_TARE);
    op_command(&op, "return");
    assert_int_equal(sent_cmd().command, PROTO_CMD_RETURN);
    op_command(&op, "clear");
    assert_int_equal(sent_cmd().command, PROTO_CMD_CLEAR_FAULT);
    op_command(&op, "jog stop");
    m = sent_cmd();
    assert_int_equal(m.command, PROTO_CMD_JOG);
    assert_int_equal(m.argument, 0);
}

static void test_bad_input_sends_nothing_and_says_why(void **state)
{
    (void)state;
    idle_machine();
    static const struct {
        const char *line, *answer;
    } cases[] = {
        { "warp 9", "unknown command 'warp'" },
        { "jog sideways", "'sideways' is no direction" },
        { "jog up -5", "above 0 and at most 1000" },
        { "jog up 5000", "above 0 and at most 1000" },
        { "jog up fast", "got 'fast'" },
        { "jog", "jog up [SPEED]" },
        { "speed nan", "got 'nan'" },
        { "tare now", "tare takes no argument" },
        { "set speed_mm_per_min fast", "nothing sent" },
        { "set speed_mm_per_min 5000", "nothing sent" }, /* above the table's 1000 mm/min */
        { "set speed_mm_per_min", "set KEY VALUE" },
        { "get no_such_key", "unknown key 'no_such_key'" },
        { "get specimen_modulus_mpa", "not the controller's: it has no SDO object" },
        { "start now please", "start takes no argument" },
        { "set a b c d", "too many words" },
    };
    double jog = op.jog_speed_mm_per_min;
    int32_t speed = op.settings.fw[PARAM_SPEED_UM_PER_MIN];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        op_command(&op, cases[i].line);
        process();
        assert_int_equal(sent_count(), 0);
        assert_log(cases[i].answer);
    }
    assert_true(jog == op.jog_speed_mm_per_min);
    assert_int_equal(op.settings.fw[PARAM_SPEED_UM_PER_MIN], speed);
    assert_false(op.quit);
    assert_int_equal(begins, 0);
}

static void test_status_and_telemetry_become_the_shown_values(void **state)
{
    (void)state;
    assert_false(op.have_status);
    send_status(PROTO_STATE_PULL, PROTO_FLAG_PEER_OK | PROTO_FLAG_TARED | PROTO_FLAG_DRIVE_ON, 0, 7000);
    send_telemetry(12345, 7000, 10, PROTO_STATE_PULL, 1234567, 234567);
    process();
    assert_true(op.have_status);
    assert_int_equal(op.status.state, PROTO_STATE_PULL);
    assert_near(op.force_n, 12.345, 1e-9);
    assert_near(op.position_mm, 1.234567, 1e-9);
    assert_near(op.extension_mm, 0.234567, 1e-9);
    /* the default neck, 5 mm x 2 mm, and the 50 mm gauge length */
    assert_near(op_stress_mpa(&op, op.force_n), 1.2345, 1e-9);
    assert_near(op_strain_pct(&op, op.extension_mm), 0.469134, 1e-9);
    /* three samples lost (counter 11..13, and 6 ms of sample time at 2 ms) */
    send_telemetry(12400, 7008, 14, PROTO_STATE_PULL, 1234600, 234600);
    process();
    assert_int_equal(op.telemetry_lost, 3);
    /* the screen shows them as they are */
    char text[8192];
    screen_view_t view = { "udp", "out", "", 100 };
    screen_render(&op, &view, text, sizeof text);
    assert_non_null(strstr(text, "state pull"));
    assert_non_null(strstr(text, "[tared drive plant-ok]"));
    assert_non_null(strstr(text, "force           12.400 N"));
    assert_non_null(strstr(text, "position      1.234600 mm"));
    assert_non_null(strstr(text, "telemetry lost 3"));
    assert_non_null(strstr(text, "fault     none"));
}

static void test_sdo_get_shows_the_value_or_the_abort(void **state)
{
    (void)state;
    idle_machine();
    op_command(&op, "get speed_mm_per_min");
    proto_sdo_t m = sent_sdo();
    assert_int_equal(m.command, PROTO_SDO_CCS_UPLOAD);
    assert_int_equal(m.index, 0x2001);
    /* another client's answer (another index) is not ours */
    send_sdo_answer(PROTO_SDO_SCS_UPLOAD, 0x2002, 1);
    send_sdo_answer(PROTO_SDO_SCS_UPLOAD, 0x2001, 7500);
    process();
    assert_log("speed_mm_per_min = 7.5 mm/min (object 0x2001: 7500)");
    assert_int_equal(op.sdo_kind, OP_SDO_NONE);
    op_command(&op, "get preload_n");
    m = sent_sdo();
    assert_int_equal(m.index, 0x2003);
    send_sdo_answer(PROTO_SDO_ABORT, 0x2003, PROTO_SDO_ABORT_NO_OBJECT);
    process();
    assert_log("get preload_n: SDO abort 0x06020000, object does not exist; nothing changed");
}

static void test_sdo_set_changes_the_method_only_when_taken(void **state)
{
    (void)state;
    idle_machine();
    op_command(&op, "set speed_mm_per_min 12.5");
    proto_sdo_t m = sent_sdo();
    assert_int_equal(m.command, PROTO_SDO_CCS_DOWNLOAD);
    assert_int_equal(m.index, 0x2001);
    assert_int_equal(m.data, 12500);
    /* one request at a time */
    op_command(&op, "get preload_n");
    assert_int_equal(sent_count(), 0);
    assert_log("wait for the answer to set speed_mm_per_min");
    send_sdo_answer(PROTO_SDO_SCS_DOWNLOAD, 0x2001, 0);
    process();
    assert_log("set speed_mm_per_min = 12.5 mm/min: the controller took it");
    assert_int_equal(op.settings.fw[PARAM_SPEED_UM_PER_MIN], 12500); /* the next START downloads it */
    /* refused by the controller: the session's method stays */
    op_command(&op, "set speed_mm_per_min 20");
    assert_int_equal(sent_sdo().data, 20000);
    send_sdo_answer(PROTO_SDO_ABORT, 0x2001, PROTO_SDO_ABORT_STATE);
    process();
    assert_log("SDO abort 0x08000022, not now");
    assert_int_equal(op.settings.fw[PARAM_SPEED_UM_PER_MIN], 12500);
    /* no answer: sent again after 250 ms, given up after 1.5 s */
    op_command(&op, "set preload_n 0.5");
    assert_int_equal(sent_sdo().data, 500);
    clock_ms += 260;
    process();
    assert_int_equal(sent_sdo().data, 500);
    clock_ms += 1300;
    process();
    assert_log("no SDO answer from the controller in 1.5 s");
    assert_int_equal(op.settings.fw[PARAM_PRELOAD_MN], param_table[PARAM_PRELOAD_MN].def);
    assert_int_equal(op.sdo_kind, OP_SDO_NONE);
}

static void test_refusals_show_their_reason_and_faults_their_name(void **state)
{
    (void)state;
    idle_machine();
    send_emcy(PROTO_EMCY_REFUSED(PROTO_REFUSED_MOVING), PROTO_STATE_IDLE, PROTO_CMD_TARE);
    process();
    assert_log("the controller refused tare: the crosshead is still moving");
    assert_log("(EMCY 0xFF1A refused_moving, in state idle)");
    assert_int_equal(op.refusals, 1);
    assert_int_equal(op.fault_code, 0); /* a refusal is no fault */
    send_emcy(PROTO_EMCY_REFUSED(PROTO_REFUSED_NOT_AUTHORIZED), PROTO_STATE_PULL, PROTO_CMD_JOG);
    process();
    assert_log("refused jog");
    assert_log("refused_not_authorized");
    send_emcy(PROTO_EMCY_ESTOP, PROTO_STATE_PULL, 0);
    send_status(PROTO_STATE_FAULT, PROTO_FLAG_PEER_OK | PROTO_FLAG_ESTOP, PROTO_EMCY_ESTOP, 9000);
    process();
    assert_log("controller: EMCY 0xFF02 estop in state pull");
    assert_int_equal(op.fault_code, PROTO_EMCY_ESTOP);
    char text[8192];
    screen_view_t view = { "udp", "out", "", 100 };
    screen_render(&op, &view, text, sizeof text);
    assert_non_null(strstr(text, "fault     estop (EMCY 0xFF02): clear it once its cause is gone"));
    assert_non_null(strstr(text, "EMCY 3 (refusals 2)"));
    send_emcy(PROTO_EMCY_NO_ERROR, PROTO_STATE_IDLE, 0);
    process();
    assert_int_equal(op.fault_code, 0);
}

/* The scripted controller's side of a start: every download answered. */
static int answer_downloads(int *starts)
{
    struct can_frame f;
    int downloads = 0;
    while (sent(&f)) {
        proto_sdo_t sdo;
        proto_host_cmd_t cmd;
        if (proto_decode_sdo(&f, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &sdo) == PROTO_OK) {
            assert_int_equal(sdo.command, PROTO_SDO_CCS_DOWNLOAD);
            param_id_t id = param_find_od(sdo.index);
            assert_int_not_equal(id, PARAM_COUNT);
            assert_int_equal((int32_t)sdo.data, op.settings.fw[id]); /* the method's value */
            send_sdo_answer(PROTO_SDO_SCS_DOWNLOAD, sdo.index, 0);
            downloads++;
        } else if (proto_decode_host_cmd(&f, &cmd) == PROTO_OK) {
            assert_int_equal(cmd.command, PROTO_CMD_START);
            assert_int_equal(cmd.source, PROTO_NODE_HOST);
            (*starts)++;
        }
    }
    return downloads;
}

static void test_start_downloads_then_starts_records_and_stop_ends_it(void **state)
{
    (void)state;
    op_command(&op, "start"); /* no STATUS heard yet: nothing to start */
    assert_int_equal(sent_count(), 0);
    assert_log("no STATUS from the controller yet");
    idle_machine();
    begin_fails = true;
    op_command(&op, "start");
    assert_int_equal(sent_count(), 0);
    assert_log("start: cannot write into /nowhere");
    assert_false(op.recording);
    begin_fails = false;
    op_command(&op, "load lab.method");
    assert_int_equal(loads, 1);
    assert_int_equal(op.settings.fw[PARAM_SPEED_UM_PER_MIN], 2000);
    op_command(&op, "start");
    assert_true(op.recording);
    assert_int_equal(begins, 2);
    int downloads = 0, starts = 0;
    for (int round = 0; round < 2 * PARAM_COUNT && starts == 0; round++) {
        downloads += answer_downloads(&starts);
        process();
        if (downloads == PARAM_COUNT)
            idle_machine();
    }
    assert_int_equal(downloads, PARAM_COUNT); /* every parameter, then START */
    assert_int_equal(starts, 1);
    /* the test runs: its samples reach the files' hook, time from START */
    send_status(PROTO_STATE_PULL, PROTO_FLAG_PEER_OK | PROTO_FLAG_TARED | PROTO_FLAG_DRIVE_ON, 0, 6000);
    send_telemetry(2500, 6250, 1, PROTO_STATE_PULL, 300000, 200000);
    send_telemetry(3100, 6252, 2, PROTO_STATE_PULL, 300200, 200200);
    process();
    assert_int_equal(samples, 2);
    assert_near(last_sample.time_s, 0.252, 1e-9);
    assert_near(last_sample.force_n, 3.1, 1e-9);
    assert_near(op.peak_n, 3.1, 1e-9);
    assert_int_equal(op.chart_n, 2);
    /* what does not fit a running test is refused, nothing sent */
    op_command(&op, "jog up");
    op_command(&op, "load other.method");
    op_command(&op, "quit");
    assert_int_equal(sent_count(), 0);
    assert_int_equal(loads, 1);
    assert_false(op.quit);
    /* stop: STOP, then the record goes on 0.5 s and the files are written */
    op_command(&op, "stop");
    assert_int_equal(sent_cmd().command, PROTO_CMD_STOP);
    send_status(PROTO_STATE_HOLD, PROTO_FLAG_PEER_OK | PROTO_FLAG_TARED, 0, 6300);
    clock_ms += 100;
    process();
    assert_int_equal(ends, 0);
    clock_ms += 450;
    process();
    assert_int_equal(ends, 1);
    assert_false(op.recording);
    assert_non_null(strstr(end_error, "stopped by the operator"));
    assert_log("test 1 ended: stopped by the operator; files in out");
    op_command(&op, "quit");
    assert_true(op.quit);
}

static void test_a_lost_stop_is_sent_again_while_it_moves(void **state)
{
    (void)state;
    idle_machine();
    op_command(&op, "start");
    int starts = 0;
    for (int round = 0; round < 2 * PARAM_COUNT && starts == 0; round++) {
        answer_downloads(&starts);
        process();
        idle_machine();
    }
    send_status(PROTO_STATE_PULL, PROTO_FLAG_PEER_OK, 0, 6000);
    process();
    op_command(&op, "stop");
    assert_int_equal(sent_cmd().command, PROTO_CMD_STOP);
    clock_ms += 300; /* STATUS still says pull: the STOP was lost */
    send_status(PROTO_STATE_PULL, PROTO_FLAG_PEER_OK, 0, 6300);
    process();
    assert_int_equal(sent_cmd().command, PROTO_CMD_STOP);
}

static void test_load_failure_keeps_the_method(void **state)
{
    (void)state;
    load_fails = true;
    int32_t speed = op.settings.fw[PARAM_SPEED_UM_PER_MIN];
    op_command(&op, "load bad.method");
    assert_log("load: bad.method:3: unknown key 'sped_mm_per_min'");
    assert_log("the method is unchanged");
    assert_int_equal(op.settings.fw[PARAM_SPEED_UM_PER_MIN], speed);
}

static void test_heartbeat_boot_up_then_every_period(void **state)
{
    (void)state;
    op_init(&op, op_port, &settings, NULL);
    op_set_heartbeat(&op, 100);
    process();
    struct can_frame f;
    assert_true(sent(&f));
    assert_int_equal(f.can_id, PROTO_ID_HEARTBEAT(PROTO_NODE_HOST));
    assert_int_equal(f.data[0], PROTO_HB_BOOTUP);
    struct can_frame sync;
    proto_encode_sync(&sync, &(proto_sync_t){ 1 });
    for (int i = 0; i < 99; i++)
        send(&sync);
    process();
    assert_false(sent(&f));
    send(&sync);
    process();
    assert_true(sent(&f));
    assert_int_equal(f.can_id, PROTO_ID_HEARTBEAT(PROTO_NODE_HOST));
    assert_int_equal(f.data[0], PROTO_HB_OPERATIONAL);
}

static void test_keys_become_commands(void **state)
{
    (void)state;
    screen_input_t in = { 0 };
    char cmd[SCREEN_INPUT_MAX + 1];
    const unsigned char up[] = { 0x1b, '[', 'A' }, down[] = { 0x1b, 'O', 'B' };
    assert_false(screen_input_byte(&in, up[0], cmd, sizeof cmd));
    assert_false(screen_input_byte(&in, up[1], cmd, sizeof cmd));
    assert_true(screen_input_byte(&in, up[2], cmd, sizeof cmd));
    assert_string_equal(cmd, "jog up");
    for (int i = 0; i < 2; i++)
        assert_false(screen_input_byte(&in, down[i], cmd, sizeof cmd));
    assert_true(screen_input_byte(&in, down[2], cmd, sizeof cmd));
    assert_string_equal(cmd, "jog down");
    assert_true(screen_input_byte(&in, ' ', cmd, sizeof cmd));
    assert_string_equal(cmd, "stop");
    /* typed: a space inside a line is a space; backspace edits; Enter ends */
    const char *typed = "set speed_mm_per_min 99";
    for (const char *p = typed; *p; p++)
        assert_false(screen_input_byte(&in, (unsigned char)*p, cmd, sizeof cmd));
    assert_false(screen_input_byte(&in, 0x7f, cmd, sizeof cmd));
    assert_false(screen_input_byte(&in, 0x7f, cmd, sizeof cmd));
    assert_false(screen_input_byte(&in, '8', cmd, sizeof cmd));
    assert_false(screen_input_byte(&in, 0x1b, cmd, sizeof cmd)); /* an arrow inside a line: ignored */
    assert_false(screen_input_byte(&in, '[', cmd, sizeof cmd));
    assert_false(screen_input_byte(&in, 'A', cmd, sizeof cmd));
    assert_true(screen_input_byte(&in, '\r', cmd, sizeof cmd));
    assert_string_equal(cmd, "set speed_mm_per_min 8");
    assert_false(screen_input_byte(&in, '\r', cmd, sizeof cmd)); /* an empty line is nothing */
    assert_false(screen_input_byte(&in, 'x', cmd, sizeof cmd));
    assert_false(screen_input_byte(&in, 0x15, cmd, sizeof cmd)); /* Ctrl-U */
    assert_int_equal(in.len, 0);
}

static void test_help_lists_the_commands_until_the_next_one(void **state)
{
    (void)state;
    char text[8192];
    screen_view_t view = { "udp", "out", "", 100 };
    op_command(&op, "help");
    assert_int_equal(sent_count(), 0);
    screen_render(&op, &view, text, sizeof text);
    assert_non_null(strstr(text, "  set KEY VALUE      write one by SDO"));
    assert_null(strstr(text, "extension  0.0100 mm")); /* the chart's place */
    op_command(&op, "speed 20");
    screen_render(&op, &view, text, sizeof text);
    assert_null(strstr(text, "set KEY VALUE      write one by SDO"));
    assert_non_null(strstr(text, "extension  0.0100 mm"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_commands_become_their_frames, setup),
        cmocka_unit_test_setup(test_bad_input_sends_nothing_and_says_why, setup),
        cmocka_unit_test_setup(test_status_and_telemetry_become_the_shown_values, setup),
        cmocka_unit_test_setup(test_sdo_get_shows_the_value_or_the_abort, setup),
        cmocka_unit_test_setup(test_sdo_set_changes_the_method_only_when_taken, setup),
        cmocka_unit_test_setup(test_refusals_show_their_reason_and_faults_their_name, setup),
        cmocka_unit_test_setup(test_start_downloads_then_starts_records_and_stop_ends_it, setup),
        cmocka_unit_test_setup(test_a_lost_stop_is_sent_again_while_it_moves, setup),
        cmocka_unit_test_setup(test_load_failure_keeps_the_method, setup),
        cmocka_unit_test_setup(test_heartbeat_boot_up_then_every_period, setup),
        cmocka_unit_test_setup(test_keys_become_commands, setup),
        cmocka_unit_test_setup(test_help_lists_the_commands_until_the_next_one, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

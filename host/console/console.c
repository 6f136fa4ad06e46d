/* console.c - the operator's node: configure, start, record (see console.h). */
#include "console.h"
#include "console_rx.h"       /* console_rx_decode */
#include "proto/proto_text.h" /* proto_*_name */
#include <stdio.h>            /* snprintf */
#include <string.h>           /* memset */

/* Syncs to wait for an answer before calling it lost. CiA 301 leaves SDO
 * timeouts to the application; 100 ms is far above one lockstep round trip. */
#define SDO_TIMEOUT_SYNCS 100U
/* A download is idempotent: on a lossy bus the request (or its answer) is
 * sent again every SDO_RETRY_SYNCS within the timeout. */
#define SDO_RETRY_SYNCS 25U
#define START_TIMEOUT_SYNCS 100U
/* START refused because the crosshead is not at rest yet: again after 20 ms,
 * ten times at most (the controller wants 10 ms of still samples). */
#define START_MOVING_WAIT_SYNCS 20U
#define START_MOVING_TRIES 10U
/* Back in IDLE with a result frame missing (lost on the bus): ask for the set
 * again (PROTO_CMD_RESULTS) every RESULTS_RETRY_SYNCS, RESULTS_TRIES times. */
#define RESULTS_RETRY_SYNCS 100U
#define RESULTS_TRIES 5U
#define BOOT_TIMEOUT_SYNCS 2000U
#define PLANT_WAIT_SYNCS 2000U

static void set_phase(console_t *c, console_phase_t phase)
{
    c->phase = phase;
    c->phase_since = c->syncs;
}

static void fail(console_t *c, const char *what)
{
    snprintf(c->error, sizeof c->error, "%s", what);
    set_phase(c, CONSOLE_FAILED);
}

void console_init(console_t *c, can_port_t *port, const int32_t fw_values[PARAM_COUNT],
                  const console_events_t *events)
{
    memset(c, 0, sizeof *c);
    c->port = port;
    c->fw_values = fw_values;
    if (events)
        c->events = *events;
    c->phase = CONSOLE_WAIT_BOOT;
    c->plant_wait_syncs = PLANT_WAIT_SYNCS;
}

void console_set_plant_wait(console_t *c, uint32_t syncs)
{
    c->plant_wait_syncs = syncs;
}

bool console_finished(const console_t *c)
{
    return c->phase == CONSOLE_DONE || c->phase == CONSOLE_FAILED;
}

void console_set_heartbeat(console_t *c, uint32_t period_syncs)
{
    c->heartbeat_syncs = period_syncs;
}

void console_set_muted(console_t *c, bool muted)
{
    c->muted = muted;
}

static uint8_t node_id(const console_t *c)
{
    return (uint8_t)c->fw_values[PARAM_HOST_NODE_ID];
}

/* Every frame the console sends goes through here. */
static void console_send(console_t *c, const struct can_frame *f)
{
    if (c->muted)
        return;
    can_send(c->port, f);
}

static void send_heartbeat(console_t *c, uint8_t state)
{
    struct can_frame f;
    proto_encode_heartbeat(&f, node_id(c), &(proto_heartbeat_t){ .state = state });
    console_send(c, &f);
}

static void send_cmd(console_t *c, uint8_t command, int32_t argument)
{
    struct can_frame f;
    /* the node id the controller takes commands from (HOST_NODE_ID, which
     * this console downloads) is ours */
    proto_host_cmd_t m = { command, argument, node_id(c) };
    proto_encode_host_cmd(&f, &m);
    console_send(c, &f);
}

void console_stop(console_t *c)
{
    send_cmd(c, PROTO_CMD_STOP, 0);
}

void console_abort(console_t *c, const char *why)
{
    console_stop(c);
    if (!console_finished(c))
        fail(c, why);
}

static void send_next_param(console_t *c)
{
    struct can_frame f;
    proto_sdo_t m = { PROTO_SDO_CCS_DOWNLOAD, param_table[c->next_param].od_index, 0,
                      (uint32_t)c->fw_values[c->next_param] };
    proto_encode_sdo(&f, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &m);
    console_send(c, &f);
    if (!c->sdo_pending)
        c->phase_since = c->syncs; /* a new request: its timeout starts */
    c->sdo_pending = true;
    c->sdo_sent_at = c->syncs;
}

static void on_sdo(console_t *c, const proto_sdo_t *m)
{
    if (c->phase != CONSOLE_CONFIGURE || !c->sdo_pending)
        return;
    const param_desc_t *d = &param_table[c->next_param];
    if (m->index != d->od_index)
        return; /* not the answer to our request */
    c->sdo_pending = false;
    if (m->command == PROTO_SDO_ABORT) {
        char msg[200];
        snprintf(msg, sizeof msg, "controller refused %s (object 0x%04X): SDO abort 0x%08X", d->key,
                 d->od_index, (unsigned)m->data);
        fail(c, msg);
        return;
    }
    if (m->command != PROTO_SDO_SCS_DOWNLOAD) {
        c->stats.malformed++;
        return;
    }
    if (++c->next_param < PARAM_COUNT)
        send_next_param(c); /* sdo_pending is false: a new request */
    else
        set_phase(c, CONSOLE_START); /* START goes out once the plant is known alive */
}

static void on_status(console_t *c, const proto_status_t *m)
{
    c->status = *m;
    c->have_status = true;
    if (c->phase == CONSOLE_START && c->start_sent && m->state != PROTO_STATE_IDLE) {
        c->left_idle = true;
        c->start_tick = m->tick;
        set_phase(c, CONSOLE_RUNNING);
    }
    if (c->phase != CONSOLE_RUNNING)
        return;
    if (m->state == PROTO_STATE_FAULT) {
        char msg[160];
        snprintf(msg, sizeof msg, "the controller stopped on a fault: %s (EMCY 0x%04X)",
                 proto_emcy_name(m->fault_code), m->fault_code);
        fail(c, msg);
    } else if (m->state == PROTO_STATE_IDLE && c->results_complete) {
        set_phase(c, CONSOLE_DONE);
    } else if (m->state == PROTO_STATE_IDLE && !c->idle_seen) {
        c->idle_seen = true; /* the results should be complete by now: see console_process */
        c->idle_since = c->syncs;
    }
}

/* The 16-bit sample time, unwrapped against the last 32-bit STATUS tick. */
static uint32_t sample_tick(const console_t *c, uint16_t time_ms)
{
    uint32_t ref = c->status.tick;
    return ref + (uint32_t)(int32_t)(int16_t)(uint16_t)(time_ms - (uint16_t)ref);
}

static void on_telem_force(console_t *c, const proto_telem_force_t *m)
{
    if (c->force_pending)
        c->stats.motion_lost++;
    if (c->have_seq) {
        /* The 8-bit counter wraps after 256 lost samples; the 16-bit sample
         * time does not (for 65 s): count by whichever sees more. */
        uint32_t by_seq = (uint8_t)(m->seq - c->last_seq - 1U);
        uint32_t period = (uint32_t)c->fw_values[PARAM_TELEMETRY_PERIOD_MS];
        uint32_t dt = (uint16_t)(m->time_ms - c->last_time_ms);
        uint32_t by_time = (period > 0 && dt >= period) ? dt / period - 1U : 0;
        c->stats.telemetry_lost += by_time > by_seq ? by_time : by_seq;
    }
    c->have_seq = true;
    c->last_seq = m->seq;
    c->last_time_ms = m->time_ms;
    c->pending = *m;
    c->force_pending = true;
}

static void on_telem_motion(console_t *c, const proto_telem_motion_t *m)
{
    if (!c->force_pending)
        return; /* its TELEM_FORCE was lost: counted there */
    c->force_pending = false;
    if (!c->left_idle || !c->have_status)
        return; /* before the test: not part of the curve */
    if (c->stats.controller_resets > 0)
        return; /* a new boot's samples, on a new clock: not this test's */
    console_sample_t s = {
        .time_s = (double)(int32_t)(sample_tick(c, c->pending.time_ms) - c->start_tick) * 1e-3,
        .position_mm = m->position_nm * 1e-6,
        .extension_mm = m->extension_nm * 1e-6,
        .force_n = c->pending.force_mN * 1e-3,
        .state = c->pending.state,
    };
    c->stats.samples++;
    if (c->events.sample)
        c->events.sample(c->events.ctx, &s);
}

static void on_result(console_t *c, const proto_result_t *m)
{
    if (m->total == 0 || m->total > PROTO_RES_COUNT) {
        c->stats.malformed++;
        return;
    }
    c->results[m->index] = *m;
    c->have_result[m->index] = true;
    c->result_total = m->total;
    uint8_t have = 0;
    for (int i = 0; i < PROTO_RES_COUNT; i++)
        have += c->have_result[i];
    c->results_complete = have >= c->result_total;
}

/* A refused command (the controller's EMCY PROTO_EMCY_REFUSED): the console's
 * own START ends the run with the reason; a refusal of anything else (another
 * node's command, say) is noted only. */
static void on_refusal(console_t *c, const proto_emcy_t *m)
{
    c->stats.refusals++;
    c->last_refusal = *m;
    if (c->phase != CONSOLE_START || !c->start_sent || m->value != PROTO_CMD_START)
        return;
    /* Moving: a plant that has just come (or a crosshead that coasts) has too
     * few still samples yet; START again a little later, a few times. */
    if (proto_emcy_refusal(m->code) == PROTO_REFUSED_MOVING && c->start_retries < START_MOVING_TRIES) {
        c->start_retries++;
        c->start_sent = false;
        c->start_not_before = c->syncs + START_MOVING_WAIT_SYNCS;
        return;
    }
    char msg[240];
    snprintf(msg, sizeof msg, "the controller refused START: %s (EMCY 0x%04X %s, in state %s)",
             proto_refusal_text(proto_emcy_refusal(m->code)), m->code, proto_emcy_name(m->code),
             proto_state_name(m->state));
    fail(c, msg);
}

static void on_emcy(console_t *c, uint8_t node, const proto_emcy_t *m)
{
    c->stats.emcys++;
    c->last_emcy = *m;
    if (node == PROTO_NODE_CONTROLLER && proto_emcy_refusal(m->code) != 0) {
        on_refusal(c, m);
    } else if (m->code != PROTO_EMCY_NO_ERROR) {
        c->fault_code = m->code;
        c->fault_emcy = *m;
    }
    if (c->events.emcy)
        c->events.emcy(c->events.ctx, node, m);
}

static void dispatch(console_t *c, const struct can_frame *f)
{
    console_rx_t rx;
    if (console_rx_decode(f, &rx) != PROTO_OK) {
        c->stats.malformed++;
        return;
    }
    switch (rx.kind) {
    case CONSOLE_RX_SYNC:
        c->syncs++;
        if (c->heartbeat_syncs > 0 && c->syncs % c->heartbeat_syncs == 0)
            send_heartbeat(c, PROTO_HB_OPERATIONAL);
        break;
    case CONSOLE_RX_HEARTBEAT:
        if (c->phase == CONSOLE_WAIT_BOOT) {
            set_phase(c, CONSOLE_CONFIGURE);
            send_next_param(c);
        } else if (rx.m.heartbeat.state == PROTO_HB_BOOTUP) {
            /* A boot-up after ours: the controller reset (watchdog, power)
             * and forgot the test, its parameters and its results. */
            c->stats.controller_resets++;
            if (!console_finished(c))
                fail(c, "the controller reset during the test (a boot-up heartbeat): the test is lost");
        }
        break;
    case CONSOLE_RX_SDO: on_sdo(c, &rx.m.sdo); break;
    case CONSOLE_RX_STATUS: on_status(c, &rx.m.status); break;
    case CONSOLE_RX_TELEM_FORCE: on_telem_force(c, &rx.m.force); break;
    case CONSOLE_RX_TELEM_MOTION: on_telem_motion(c, &rx.m.motion); break;
    case CONSOLE_RX_RESULT: on_result(c, &rx.m.result); break;
    case CONSOLE_RX_EMCY: on_emcy(c, rx.node, &rx.m.emcy); break;
    case CONSOLE_RX_NONE: break; /* traffic between other nodes */
    }
}

void console_feed(console_t *c, const struct can_frame *f)
{
    c->stats.frames++;
    dispatch(c, f);
}

void console_attach(console_t *c)
{
    if (c->phase != CONSOLE_WAIT_BOOT)
        return;
    set_phase(c, CONSOLE_CONFIGURE);
    send_next_param(c);
}

void console_process(console_t *c)
{
    struct can_frame f;
    if (!c->booted) { /* CiA 301: a node announces itself once, at boot */
        c->booted = true;
        if (c->heartbeat_syncs > 0)
            send_heartbeat(c, PROTO_HB_BOOTUP);
    }
    while (can_recv(c->port, &f) == CAN_OK)
        console_feed(c, &f);
    console_poll(c);
}

void console_poll(console_t *c)
{
    uint32_t waited = c->syncs - c->phase_since;
    switch (c->phase) {
    case CONSOLE_WAIT_BOOT:
        if (waited > BOOT_TIMEOUT_SYNCS)
            fail(c, "no heartbeat from the controller");
        break;
    case CONSOLE_CONFIGURE:
        if (c->sdo_pending && waited > SDO_TIMEOUT_SYNCS) {
            char msg[160];
            snprintf(msg, sizeof msg, "no SDO answer from the controller for %s", param_table[c->next_param].key);
            fail(c, msg);
        } else if (c->sdo_pending && c->syncs - c->sdo_sent_at >= SDO_RETRY_SYNCS) {
            c->stats.sdo_retries++;
            send_next_param(c);
        }
        break;
    case CONSOLE_START:
        if (!c->start_sent && c->have_status && (c->status.flags & PROTO_FLAG_PEER_OK) &&
            (int32_t)(c->syncs - c->start_not_before) >= 0) {
            send_cmd(c, PROTO_CMD_START, 0);
            c->start_sent = true;
            c->phase_since = c->syncs;
        } else if (!c->start_sent && waited > c->plant_wait_syncs) {
            fail(c, "the controller does not see its plant (no PEER_OK in STATUS): is the plant running, "
                    "or did it refuse to start?");
        } else if (c->start_sent && waited > START_TIMEOUT_SYNCS) {
            fail(c, "the controller did not start the test");
        }
        break;
    case CONSOLE_RUNNING:
        if (c->idle_seen && !c->results_complete && c->syncs - c->idle_since > RESULTS_RETRY_SYNCS) {
            if (c->results_requests >= RESULTS_TRIES) {
                fail(c, "the controller's result set stayed incomplete (frames lost?)");
                break;
            }
            send_cmd(c, PROTO_CMD_RESULTS, 0);
            c->results_requests++;
            c->idle_since = c->syncs;
        }
        break;
    default:
        break;
    }
}

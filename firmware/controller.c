/* controller.c - the 1 kHz tick that ties the modules to the HAL (see controller.h). */
#include "controller.h"
#include "hal/hal.h"    /* hal_*: the only door to the machine */
#include "acquire.h"    /* acq_t: force, position, extension */
#include "fixed.h"      /* fx_sat_i32 */
#include "motion.h"     /* motion_t: reference and position loop */
#include "nmt.h"        /* nmt_t: NMT slave, heartbeat */
#include "params.h"     /* param_get, param_reset */
#include "safety.h"     /* safety_t: fault causes */
#include "sdo.h"        /* sdo_t: parameter server */
#include "sequence.h"   /* seq_t: the test's states */
#include "telemetry.h"  /* tele_t: SYNC, samples, STATUS, results */

/* Every module's state, and the controller's own. Static: no heap, one instance. */
static struct {
    acq_t acq;
    safety_t safety;
    seq_t seq;
    motion_t motion;
    analysis_t analysis;
    sdo_t sdo;
    nmt_t nmt;
    tele_t tele;
    uint32_t now;
    bool fresh;                 /* this tick's sample was new */
    bool method_ok;             /* the test method's parameters fit together (analysis_cfg_check) */
    uint16_t fault_code;
    int32_t fault_value;
    uint32_t preload_end_tick;
    bool protocol_seen;         /* a protocol error happened ... */
    uint32_t protocol_last_tick;/* ... last at this tick */
    bool refusal_sent;          /* a refusal's EMCY went out ... */
    uint32_t refusal_last_tick; /* ... at this tick */
    bool host_heard;            /* the console's heartbeat came ... */
    uint32_t host_last_tick;    /* ... last at this tick */
    uint16_t emcy_unsent;       /* causes whose EMCY could not go out (bus-off): sent once it can */
    ctl_view_t view;
} ctl;

/* ---- output helpers ---------------------------------------------------------- */
static void send(const struct can_frame *f)
{
    if (!hal_can_send(f))
        ctl.view.tx_failed++;
}

/* false when the port refused it (bus-off); true when sent or not due */
static bool send_emcy(uint16_t code, uint8_t errreg, int32_t value)
{
    /* CiA 301: EMCY is produced in operational and pre-operational only */
    if (ctl.nmt.state == PROTO_HB_STOPPED)
        return true;
    proto_emcy_t m = { .code = code, .error_register = errreg, .state = ctl.seq.state, .value = value };
    struct can_frame f;
    proto_encode_emcy(&f, PROTO_NODE_CONTROLLER, &m);
    if (!hal_can_send(&f)) {
        ctl.view.tx_failed++;
        return false;
    }
    ctl.view.emcy_sent++;
    return true;
}

static bool send_cause_emcy(safety_cause_t c)
{
    return send_emcy(safety_emcy_code(c), safety_error_register(c), ctl.safety.value[c]);
}

/* ---- configuration from the parameter table ----------------------------------- */
static int32_t um_per_min_to_nm_per_s(int32_t um_per_min)
{
    return fx_sat_i32((int64_t)um_per_min * 50 / 3); /* * 1000 nm/um / 60 s/min */
}

/* The most a crosshead can move in one tick: four times the top speed (a
 * drive overshoots, an encoder count lags), and never under 50 um, which no
 * sensor noise reaches. Beyond it, a position is no reading. */
static int32_t encoder_step_max_nm(int32_t max_velocity_nm_per_s)
{
    int32_t step = fx_sat_i32((int64_t)max_velocity_nm_per_s * 4 / 1000);
    return step > 50000 ? step : 50000;
}

/* ---- the end-of-test analysis -------------------------------------------------------- */
/* One tick's share of the result set's computation after a break (at most
 * ANALYSIS_JOB_UNITS_PER_TICK units: the whole set in one tick would be ~270 000
 * instructions on a Cortex-M3, 4 ms at 72 MHz); once it is done, the set goes
 * out, one RESULT frame a tick, and the view has it. */
static void analysis_step(uint32_t budget)
{
    if (!analysis_finishing(&ctl.analysis) || !analysis_finish_step(&ctl.analysis, budget))
        return;
    tele_results_begin(&ctl.tele, (uint8_t)ctl.seq.tests);
    ctl.view.result_set_seq = (uint8_t)ctl.seq.tests;
    for (uint32_t i = 0; i < PROTO_RES_COUNT; i++)
        ctl.view.results[i] = ctl.analysis.res[i];
}

static void configure(void)
{
    acq_cfg_t ac = {
        .cal_zero_counts = param_get(PARAM_CAL_ZERO_COUNTS),
        .cal_span_counts = param_get(PARAM_CAL_SPAN_COUNTS),
        .cal_span_mN = param_get(PARAM_CAL_SPAN_MN),
        .lead_nm = param_get(PARAM_LEAD_NM),
        .counts_per_rev = param_get(PARAM_ENCODER_COUNTS_PER_REV),
        .compliance_nm_per_kN = param_get(PARAM_FRAME_COMPLIANCE_NM_PER_KN),
        .tare_samples = (uint32_t)param_get(PARAM_TARE_MS),
    };
    motion_cfg_t mc = {
        .gain_per_s = param_get(PARAM_POSITION_GAIN_PER_S),
        .max_velocity_nm_per_s = um_per_min_to_nm_per_s(param_get(PARAM_MAX_SPEED_UM_PER_MIN)),
    };
    safety_cfg_t sc = {
        /* N * pct / 100 * 1000 mN; <= 1.5e9 for every allowed value */
        .overload_mN = fx_sat_i32((int64_t)param_get(PARAM_CAPACITY_N) * param_get(PARAM_OVERLOAD_PCT) * 10),
        .travel_min_nm = param_get(PARAM_TRAVEL_MIN_NM),
        .travel_max_nm = param_get(PARAM_TRAVEL_MAX_NM),
        .heartbeat_timeout_ticks = (uint32_t)param_get(PARAM_HEARTBEAT_TIMEOUT_MS),
        .host_timeout_ticks = (uint32_t)param_get(PARAM_HOST_TIMEOUT_MS),
        .sensor_timeout_ticks = (uint32_t)param_get(PARAM_SENSOR_TIMEOUT_MS),
        .stall_error_nm = param_get(PARAM_STALL_ERROR_NM),
        .encoder_step_max_nm = encoder_step_max_nm(mc.max_velocity_nm_per_s),
    };
    seq_cfg_t qc = {
        .preload_mN = param_get(PARAM_PRELOAD_MN),
        .break_activation_mN = param_get(PARAM_BREAK_ACTIVATION_MN),
        .break_threshold_pct = param_get(PARAM_BREAK_THRESHOLD_PCT),
        .break_sharp_pct = param_get(PARAM_BREAK_SHARP_PCT),
        .max_velocity_nm_per_s = mc.max_velocity_nm_per_s,
    };
    analysis_cfg_t nc = {
        .neck_width_um = param_get(PARAM_NECK_WIDTH_UM),
        .thickness_um = param_get(PARAM_THICKNESS_UM),
        .gauge_length_um = param_get(PARAM_GAUGE_LENGTH_UM),
        .capacity_N = param_get(PARAM_CAPACITY_N),
        .verified_min_pct_x100 = param_get(PARAM_VERIFIED_MIN_PCT_X100),
        .compliance_nm_per_kN = param_get(PARAM_FRAME_COMPLIANCE_NM_PER_KN),
        .activation_mN = param_get(PARAM_BREAK_ACTIVATION_MN),
        .modulus_method = (uint8_t)param_get(PARAM_MODULUS_METHOD),
        .strain_lo_ppm = param_get(PARAM_MODULUS_STRAIN_LO_PPM),
        .strain_hi_ppm = param_get(PARAM_MODULUS_STRAIN_HI_PPM),
        .force_lo_mN = param_get(PARAM_MODULUS_FORCE_LO_MN),
        .force_hi_mN = param_get(PARAM_MODULUS_FORCE_HI_MN),
        .toe_compensation = (uint8_t)param_get(PARAM_TOE_COMPENSATION),
        .yield_dip_pct_x100 = param_get(PARAM_YIELD_DIP_PCT_X100),
        .yield_offset_ppm = param_get(PARAM_YIELD_OFFSET_PPM),
    };
    /* the windows are checked as pairs when a test starts, not per download:
     * the console writes lower before upper, so a new pair is briefly crossed */
    ctl.method_ok = analysis_cfg_check(&nc) == ANALYSIS_CFG_OK;
    tele_cfg_t tc = { .period_ticks = (uint32_t)param_get(PARAM_TELEMETRY_PERIOD_MS) };
    acq_configure(&ctl.acq, &ac);
    motion_configure(&ctl.motion, &mc);
    safety_configure(&ctl.safety, &sc);
    seq_configure(&ctl.seq, &qc);
    /* a result set being computed is the broken test's configuration's: a
     * new one (a download of the test method or the specimen, PARAM_IDLE: in
     * IDLE within the ~135 ticks after a break) finishes it first, at once */
    while (analysis_finishing(&ctl.analysis) && !analysis_cfg_equal(&ctl.analysis.cfg, &nc))
        analysis_step(UINT32_MAX);
    analysis_configure(&ctl.analysis, &nc);
    tele_configure(&ctl.tele, &tc);
}

/* ---- the one shutdown path ------------------------------------------------------ */
/* Every fault comes here: FAULT, motor off (the drive command of this tick is
 * (0, false)), one EMCY for each new cause; one the port refuses (bus-off)
 * goes out as soon as it can (send_unsent_emcys). */
static void ctl_shutdown(uint16_t causes)
{
    for (uint32_t c = 0; c < SAFETY_CAUSE_COUNT; c++) {
        if (!(causes & SAFETY_BIT(c)))
            continue;
        int32_t value = ctl.safety.value[c];
        if (!send_cause_emcy((safety_cause_t)c))
            ctl.emcy_unsent |= SAFETY_BIT(c);
        if (ctl.fault_code == 0) {
            ctl.fault_code = safety_emcy_code((safety_cause_t)c);
            ctl.fault_value = value;
        }
    }
    motion_off(&ctl.motion);
    analysis_abort(&ctl.analysis);
    seq_fault(&ctl.seq);
}

/* Back on the bus: the EMCYs of the causes that struck while off it, in the
 * order of precedence (the bus-off's own first: CiA 301 "recovered from bus-off"). */
static void send_unsent_emcys(void)
{
    for (uint32_t c = 0; c < SAFETY_CAUSE_COUNT && ctl.emcy_unsent; c++) {
        if (!(ctl.emcy_unsent & SAFETY_BIT(c)))
            continue;
        if (!send_cause_emcy((safety_cause_t)c))
            return;
        ctl.emcy_unsent &= (uint16_t)~SAFETY_BIT(c);
    }
}

/* ---- entry actions ---------------------------------------------------------------- */
static void enter(const seq_event_t *ev)
{
    int32_t pos = ctl.acq.position_nm;
    switch (ev->state) {
    case PROTO_STATE_TARE:
        motion_off(&ctl.motion);
        acq_tare_begin(&ctl.acq);
        break;
    case PROTO_STATE_PRELOAD:
        motion_run_um_per_min(&ctl.motion, param_get(PARAM_SPEED_UM_PER_MIN), pos);
        break;
    case PROTO_STATE_PULL:
        acq_zero_extension(&ctl.acq);
        analysis_begin(&ctl.analysis, ctl.now);
        ctl.preload_end_tick = ctl.now;
        break;
    case PROTO_STATE_BROKEN:
        motion_off(&ctl.motion);
        /* the results are computed over the next ticks (analysis_step) */
        analysis_finish_begin(&ctl.analysis, ev->break_method);
        break;
    case PROTO_STATE_RETURN:
        motion_goto(&ctl.motion, ctl.seq.start_position_nm, param_get(PARAM_RETURN_SPEED_UM_PER_MIN), pos);
        break;
    case PROTO_STATE_JOG:
        motion_run_nm_per_s(&ctl.motion, ctl.seq.jog_nm_per_s, pos);
        break;
    case PROTO_STATE_IDLE:
        if (ctl.fault_code != 0) { /* leaving FAULT: CiA 301 error reset */
            ctl.fault_code = 0;
            ctl.fault_value = 0;
            safety_acknowledge(&ctl.safety);
            send_emcy(PROTO_EMCY_NO_ERROR, 0, 0);
        }
        motion_off(&ctl.motion);
        break;
    default: /* HOLD, FAULT, INIT: a test in progress ends without results */
        motion_off(&ctl.motion);
        analysis_abort(&ctl.analysis);
        break;
    }
}

static void apply(const seq_event_t *ev)
{
    if (ev->entered)
        enter(ev);
}

static seq_in_t seq_inputs(void)
{
    return (seq_in_t){
        .fresh = ctl.fresh,
        .force_filt_mN = ctl.acq.force_filt_mN,
        .position_nm = ctl.acq.position_nm,
        .tare_done = acq_tare_done(&ctl.acq),
        .motion_done = ctl.motion.out.done,
        .peer_ok = ctl.safety.peer_ok,
        .ready = ctl.acq.cal_ok,
        .limits = safety_limits(&ctl.safety),
        .fault_clearable = safety_clearable(&ctl.safety),
        .can_move = nmt_operational(&ctl.nmt),
        .method_conflict = !ctl.method_ok,
        .at_rest = ACQ_AT_REST(&ctl.acq),
    };
}

/* ---- bus in ------------------------------------------------------------------------ */
/* A malformed or unknown frame for us: count it; one EMCY per burst. */
static void protocol_error(uint32_t *counter, uint32_t can_id)
{
    (*counter)++;
    bool quiet = !ctl.protocol_seen || (ctl.now - ctl.protocol_last_tick) >= CTL_PROTOCOL_QUIET_TICKS;
    ctl.protocol_seen = true;
    ctl.protocol_last_tick = ctl.now;
    if (quiet)
        send_emcy(PROTO_EMCY_PROTOCOL, PROTO_ERRREG_GENERIC | PROTO_ERRREG_COMMUNICATION, (int32_t)can_id);
}

static void reset(bool node);

/* CiA 301's error register as it stands: the causes of this fault episode in
 * FAULT, nothing outside it. */
static uint8_t error_register_now(void)
{
    uint8_t reg = 0;
    if (ctl.fault_code == 0)
        return 0;
    for (uint32_t c = 0; c < SAFETY_CAUSE_COUNT; c++)
        if (ctl.safety.reported & SAFETY_BIT(c))
            reg |= safety_error_register((safety_cause_t)c);
    return reg;
}

/* A host command refused: counted, and its reason on the bus in an EMCY (none
 * in NMT STOPPED, where CiA 301 allows none and the heartbeat says why). One
 * EMCY a tick at most: a host that sends a tick's worth of bad commands
 * (CTL_RX_PER_TICK) must not put as many EMCYs on the bus ahead of the drive
 * command. The view counts every one. */
static void refused(uint8_t command, uint8_t why)
{
    ctl.view.commands_refused++;
    ctl.view.last_refusal = why;
    if (ctl.refusal_sent && ctl.refusal_last_tick == ctl.now)
        return;
    ctl.refusal_sent = true;
    ctl.refusal_last_tick = ctl.now;
    send_emcy(PROTO_EMCY_REFUSED(why), error_register_now(), command);
}

static void on_host_cmd(const struct can_frame *f)
{
    proto_host_cmd_t m;
    if (proto_decode_host_cmd(f, &m) != PROTO_OK) {
        protocol_error(&ctl.view.frames_malformed, f->can_id);
        return;
    }
    ctl.view.commands++;
    /* Command authority: one host moves the machine. A CAN frame does not say
     * who sent it, so HOST_CMD does (Source); another node's STOP is taken
     * (stopping is always safe), and RESULTS only repeats what is public. */
    if (m.source != (uint8_t)param_get(PARAM_HOST_NODE_ID) && m.command != PROTO_CMD_STOP &&
        m.command != PROTO_CMD_RESULTS) {
        ctl.view.commands_foreign++;
        refused(m.command, PROTO_REFUSED_NOT_AUTHORIZED);
        return;
    }
    if (!nmt_operational(&ctl.nmt)) { /* RPDOs are off outside operational */
        refused(m.command, PROTO_REFUSED_NOT_OPERATIONAL);
        return;
    }
    if (m.command == PROTO_CMD_RESULTS) {
        if (analysis_finishing(&ctl.analysis))
            return; /* deferred: the whole set goes out as soon as it is computed */
        if (!ctl.analysis.final) {
            refused(m.command, PROTO_REFUSED_NO_RESULTS);
            return;
        }
        tele_results_begin(&ctl.tele, (uint8_t)ctl.seq.tests);
        return;
    }
    seq_in_t in = seq_inputs();
    seq_event_t ev = seq_command(&ctl.seq, m.command, m.argument, &in);
    if (ev.verdict != SEQ_ACCEPTED)
        refused(m.command, ev.verdict);
    apply(&ev);
}

static void on_sdo(const struct can_frame *f)
{
    if (!nmt_sdo_allowed(&ctl.nmt))
        return;
    struct can_frame reply;
    sdo_result_t r = sdo_handle(&ctl.sdo, f, seq_busy(&ctl.seq), &reply);
    if (r == SDO_MALFORMED) {
        protocol_error(&ctl.view.frames_malformed, f->can_id);
        return;
    }
    if (r == SDO_REPLIED || r == SDO_WRITTEN)
        send(&reply);
    if (r == SDO_WRITTEN)
        configure();
}

static void on_nmt(const struct can_frame *f)
{
    switch (nmt_handle(&ctl.nmt, f)) {
    case NMT_MALFORMED:
        protocol_error(&ctl.view.frames_malformed, f->can_id);
        break;
    case NMT_NOT_FOR_US:
        ctl.view.frames_foreign++;
        break;
    case NMT_STATE_CHANGED:
        if (!nmt_operational(&ctl.nmt)) { /* stopped / pre-operational: stop the motor */
            seq_in_t in = seq_inputs();
            seq_event_t ev = seq_command(&ctl.seq, PROTO_CMD_STOP, 0, &in);
            apply(&ev);
        }
        break;
    case NMT_RESET_NODE:
        reset(true);
        break;
    case NMT_RESET_COMM:
        reset(false);
        break;
    default:
        break;
    }
}

/* The console's heartbeat (CiA 301 heartbeat consumer): its silence stops a
 * running machine (safety, SAFETY_HOST_LOST); a console that never sent one
 * is not watched, so a console without a heartbeat still works. */
static void on_host_heartbeat(const struct can_frame *f)
{
    proto_heartbeat_t m;
    if (proto_decode_heartbeat(f, (uint8_t)param_get(PARAM_HOST_NODE_ID), &m) != PROTO_OK) {
        protocol_error(&ctl.view.frames_malformed, f->can_id);
        return;
    }
    ctl.host_heard = true;
    ctl.host_last_tick = ctl.now;
    ctl.view.host_heartbeats++;
}

/* Node 1's receive objects: NMT, RPDO1 (host commands), SDO. Its other RPDOs
 * exist in the connection set but carry nothing here: unknown. Anything else on
 * the bus is another node's business. */
static void dispatch(const struct can_frame *f)
{
    ctl.view.frames_rx++;
    if (f->can_id & CAN_EFF_FLAG) {
        ctl.view.frames_foreign++;
        return;
    }
    uint32_t id = f->can_id & CAN_SFF_MASK;
    switch (id) {
    case PROTO_ID_NMT:
        on_nmt(f);
        break;
    case PROTO_ID_HOST_CMD:
        on_host_cmd(f);
        break;
    case PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER):
        on_sdo(f);
        break;

    case 0x300U + PROTO_NODE_CONTROLLER: /* RPDO2..4 */
    case 0x400U + PROTO_NODE_CONTROLLER:
    case 0x500U + PROTO_NODE_CONTROLLER:
        protocol_error(&ctl.view.frames_unknown, f->can_id);
        break;
    default:
        if (id == PROTO_ID_HEARTBEAT((uint32_t)param_get(PARAM_HOST_NODE_ID)))
            on_host_heartbeat(f);
        else
            ctl.view.frames_foreign++;
        break;
    }
}

static void receive(void)
{
    struct can_frame f;
    for (uint32_t n = 0; n < CTL_RX_PER_TICK && hal_can_receive(&f); n++)
        dispatch(&f);
}

/* ---- status ------------------------------------------------------------------------ */
static uint8_t flags_now(bool drive_on)
{
    uint8_t fl = 0;
    uint8_t lim = safety_limits(&ctl.safety);
    if (ctl.acq.tared) fl |= PROTO_FLAG_TARED;
    if (ctl.seq.armed) fl |= PROTO_FLAG_ARMED;
    if (ctl.seq.broken) fl |= PROTO_FLAG_BROKEN;
    if (ctl.analysis.final) fl |= PROTO_FLAG_RESULTS;
    if (drive_on) fl |= PROTO_FLAG_DRIVE_ON;
    if (ctl.acq.inputs & HAL_IN_ESTOP) fl |= PROTO_FLAG_ESTOP;
    if (lim & (SAFETY_LIMIT_LOWER | SAFETY_LIMIT_UPPER)) fl |= PROTO_FLAG_LIMIT;
    if (ctl.safety.peer_ok) fl |= PROTO_FLAG_PEER_OK;
    return fl;
}

static void update_view(int32_t v_nm_per_s, bool enable, uint8_t flags)
{
    ctl_view_t *v = &ctl.view;
    v->tick = ctl.now;
    v->state = ctl.seq.state;
    v->nmt_state = ctl.nmt.state;
    v->flags = flags;
    v->fault_code = ctl.fault_code;
    v->fault_value = ctl.fault_value;
    v->fault_causes = ctl.safety.active;
    v->force_mN = ctl.acq.force_mN;
    v->force_filt_mN = ctl.acq.force_filt_mN;
    v->force_cal_mN = ctl.acq.force_cal_mN;
    v->tare_mN = ctl.acq.tare_mN;
    v->position_nm = ctl.acq.position_nm;
    v->extension_nm = ctl.acq.extension_nm;
    v->reference_nm = fx_sat_i32(ctl.motion.ref_nm);
    v->following_error_nm = ctl.motion.out.following_error_nm;
    v->drive_velocity_nm_per_s = v_nm_per_s;
    v->drive_enable = enable;
    v->start_position_nm = ctl.seq.start_position_nm;
    v->tests = ctl.seq.tests;
    v->preload_end_tick = ctl.preload_end_tick;
    v->samples = ctl.acq.samples;
    v->sample_seq_gaps = ctl.acq.seq_gaps;
    v->sdo_downloads = ctl.sdo.downloads;
    v->sdo_uploads = ctl.sdo.uploads;
    v->sdo_aborts = ctl.sdo.aborts;
    v->last_sdo_abort = ctl.sdo.last_abort;
    v->results_final = ctl.analysis.final; /* the results themselves: copied when computed (analysis_step) */
}

/* The states in which the machine works for someone: a test, or a motion. */
static bool host_needed(void)
{
    switch (ctl.seq.state) {
    case PROTO_STATE_TARE:
    case PROTO_STATE_PRELOAD:
    case PROTO_STATE_PULL:
    case PROTO_STATE_BROKEN:
    case PROTO_STATE_RETURN:
    case PROTO_STATE_JOG:
        return true;
    default:
        return false;
    }
}

/* ---- init, reset, tick -------------------------------------------------------------- */
/* node: a full reset (parameters to defaults, every module); else communication
 * only (NMT, telemetry, SDO, counters), which stops the motor as well. */
static void reset(bool node)
{
    struct can_frame bootup;
    if (node) {
        param_reset();
        acq_cfg_t ac = { 0 };
        motion_cfg_t mc = { 0 };
        safety_cfg_t sc = { 0 };
        seq_cfg_t qc = { 0 };
        analysis_cfg_t nc = { 0 };
        acq_init(&ctl.acq, &ac);
        motion_init(&ctl.motion, &mc);
        safety_init(&ctl.safety, &sc);
        seq_init(&ctl.seq, &qc);
        analysis_init(&ctl.analysis, &nc);
        ctl.fault_code = 0;
        ctl.fault_value = 0;
        ctl.preload_end_tick = 0;
    } else {
        seq_in_t in = seq_inputs();
        seq_event_t ev = seq_command(&ctl.seq, PROTO_CMD_STOP, 0, &in);
        apply(&ev);
    }
    tele_cfg_t tc = { .period_ticks = 1 };
    tele_init(&ctl.tele, &tc, ctl.now);
    sdo_init(&ctl.sdo);
    ctl.protocol_seen = false;
    ctl.refusal_sent = false;
    ctl.host_heard = false;
    ctl.emcy_unsent = 0;
    uint32_t tx_failed = ctl.view.tx_failed;
    ctl.view = (ctl_view_t){ 0 };
    ctl.view.tx_failed = tx_failed;
    ctl.view.result_set_seq = (uint8_t)ctl.seq.tests; /* a result set survives a communication reset */
    for (uint32_t i = 0; i < PROTO_RES_COUNT; i++)
        ctl.view.results[i] = ctl.analysis.res[i];
    configure();
    nmt_init(&ctl.nmt, ctl.now, &bootup);
    send(&bootup);
    update_view(0, false, flags_now(false));
}

void ctl_init(void)
{
    ctl.view = (ctl_view_t){ 0 };
    hal_init();
    ctl.now = hal_ticks();
    reset(true);
}

void ctl_tick(void)
{
    /* 1. time and sample */
    hal_sample_t sample;
    ctl.now = hal_ticks();
    hal_sample_read(&sample);
    ctl.fresh = acq_tick(&ctl.acq, &sample);

    /* 2. input safety */
    bool bus_off = hal_can_bus_off();
    safety_in_t si = {
        .force_cal_mN = ctl.acq.force_cal_mN,
        .adc_counts = ctl.acq.adc_counts,
        .position_nm = ctl.acq.position_nm,
        .inputs = ctl.acq.inputs,
        .peer_silence_ticks = hal_peer_silence_ticks(),
        .host_silence_ticks = ctl.host_heard ? ctl.now - ctl.host_last_tick : UINT32_MAX,
        .host_needed = host_needed(),
        .bus_off = bus_off,
        .sensor_seen = ctl.acq.seen,
        .sensor_stale_ticks = ctl.acq.stale_ticks,
        .position_step_nm = ctl.fresh ? ctl.acq.position_step_nm : 0,
        .position_step_ticks = ctl.acq.position_step_ticks,
    };
    uint16_t causes = safety_check_inputs(&ctl.safety, &si);
    if (causes)
        ctl_shutdown(causes);
    if (!bus_off)
        send_unsent_emcys();
    if (ctl.seq.state == PROTO_STATE_INIT) {
        seq_event_t ev = seq_start(&ctl.seq);
        apply(&ev);
    }

    /* 3. bus in */
    receive();

    /* 4. analysis hook (a sample of the pull, or the results' share after
     * the break), then the sequence */
    analysis_step(ANALYSIS_JOB_UNITS_PER_TICK);
    if (ctl.seq.state == PROTO_STATE_PULL && ctl.fresh) {
        analysis_sample_t as = {
            .tick = ctl.now, .force_mN = ctl.acq.force_mN, .force_filt_mN = ctl.acq.force_filt_mN,
            .position_nm = ctl.acq.position_nm, .extension_nm = ctl.acq.extension_nm,
        };
        analysis_sample(&ctl.analysis, &as);
    }
    seq_in_t in = seq_inputs();
    seq_event_t ev = seq_tick(&ctl.seq, &in);
    apply(&ev);

    /* 5. motion, 6. motion safety */
    motion_out_t mo = motion_tick(&ctl.motion, ctl.acq.position_nm);
    safety_motion_t sm = { mo.velocity_nm_per_s, mo.enable, mo.following_error_nm };
    causes = safety_check_motion(&ctl.safety, &sm);
    if (causes)
        ctl_shutdown(causes);

    /* 7. drive: (0, false) unless a motion runs outside FAULT */
    bool enable = ctl.motion.mode != MOTION_OFF && ctl.seq.state != PROTO_STATE_FAULT && mo.enable;
    int32_t v_nm_per_s = enable ? mo.velocity_nm_per_s : 0;
    hal_drive_write(v_nm_per_s, enable);

    /* 8. SYNC */
    struct can_frame f, f2;
    tele_sync(&ctl.tele, &f);
    send(&f);

    /* 9. telemetry, results, STATUS, heartbeat */
    uint8_t flags = flags_now(enable);
    if (nmt_operational(&ctl.nmt)) {
        tele_sample_t ts = {
            .force_mN = ctl.acq.force_mN, .position_nm = ctl.acq.position_nm,
            .extension_nm = ctl.acq.extension_nm, .state = ctl.seq.state,
        };
        if (tele_sample(&ctl.tele, ctl.now, &ts, &f, &f2)) {
            send(&f);
            send(&f2);
        }
        if (tele_results_next(&ctl.tele, ctl.analysis.res, &f))
            send(&f);
        proto_status_t st = {
            .state = ctl.seq.state, .flags = flags, .fault_code = ctl.fault_code, .tick = ctl.now,
        };
        if (tele_status(&ctl.tele, ctl.now, &st, &f))
            send(&f);
    }
    if (nmt_tick(&ctl.nmt, ctl.now, &f))
        send(&f);

    /* 10. view */
    update_view(v_nm_per_s, enable, flags);
}

const ctl_view_t *ctl_view(void)
{
    return &ctl.view;
}

/* fw_harness.c - the controller in lockstep with a tiny plant (see fw_harness.h). */
#include "fw_harness.h"
#include <setjmp.h>              /* for cmocka.h */
#include <stdarg.h>              /* for cmocka.h */
#include <stddef.h>              /* for cmocka.h */
#include <cmocka.h>              /* will_return */
#include <math.h>                /* floor, llround, sqrt, log, cos */
#include "firmware/controller.h" /* ctl_init, ctl_tick, ctl_view */
#include "proto/proto.h"         /* encoders for the frames sent in */
#include "hal_mock.h"            /* hal_mock */

fw_plant_t fw_plant;
hal_sample_t fw_feed;

/* The defaults of params.def, restated here as the plant's truth. */
#define LEAD_NM 5000000.0
#define COUNTS_PER_REV 1048576.0
#define SPAN_COUNTS 4294967.0
#define SPAN_MN 10000000.0

double fw_mN_per_count(void) { return SPAN_MN / SPAN_COUNTS; }
double fw_nm_per_count(void) { return LEAD_NM / COUNTS_PER_REV; }

/* Deterministic normal noise: an LCG and the Box-Muller transform. */
static double uniform01(void)
{
    fw_plant.noise_state = fw_plant.noise_state * 1664525U + 1013904223U;
    return ((fw_plant.noise_state >> 8) + 0.5) / 16777216.0;
}

static double gauss(void)
{
    double u = uniform01(), v = uniform01();
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

static void make_sample(void)
{
    fw_feed.fresh = fw_plant.sensor_on;
    if (!fw_plant.sensor_on)
        return;
    double f = fw_plant.force_mN + fw_plant.offset_mN + fw_plant.extra_mN;
    if (fw_plant.noise_mN > 0)
        f += fw_plant.noise_mN * gauss();
    double counts = floor(f / fw_mN_per_count() + 0.5);
    if (counts > 8388607.0) counts = 8388607.0;
    if (counts < -8388608.0) counts = -8388608.0;
    fw_feed.adc_counts = fw_plant.adc_override ? fw_plant.adc_override : (int32_t)counts;
    fw_feed.encoder_counts = (int32_t)floor(fw_plant.pos_nm / fw_nm_per_count()) + fw_plant.encoder_offset_counts;
    fw_feed.inputs = fw_plant.inputs;
    fw_feed.seq = (uint8_t)(fw_plant.seq++ & 0x0FU);
}

static void plant_step(void)
{
    const double dt = 0.001;
    double cmd = hal_mock.drive_enable ? hal_mock.drive_velocity_nm_per_s : 0.0;
    if (fw_plant.jammed) {
        fw_plant.vel_nm_per_s = 0;
    } else if (!hal_mock.drive_enable) {
        fw_plant.vel_nm_per_s = 0; /* brakes at once */
    } else {
        /* exact first-order lag over the step, position integrated exactly */
        double a = exp(-dt / fw_plant.tau_s);
        double v0 = fw_plant.vel_nm_per_s;
        fw_plant.pos_nm += cmd * dt + (v0 - cmd) * fw_plant.tau_s * (1.0 - a);
        fw_plant.vel_nm_per_s = cmd + (v0 - cmd) * a;
    }
    double stretch = fw_plant.pos_nm - fw_plant.start_nm - fw_plant.slack_nm;
    fw_plant.force_mN = (!fw_plant.broken && stretch > 0) ? fw_plant.k_mN_per_nm * stretch : 0.0;
    if (!fw_plant.broken && fw_plant.k_mN_per_nm > 0 && fw_plant.force_mN > fw_plant.break_mN) {
        fw_plant.broken = true;
        fw_plant.break_tick = hal_mock.ticks;
        fw_plant.force_mN = 0;
    }
    if (fw_plant.force_mN > fw_plant.peak_mN)
        fw_plant.peak_mN = fw_plant.force_mN;
    if (fw_plant.heartbeat_on)
        fw_plant.silence = (fw_plant.silence + 1U) % 100U;
    else if (fw_plant.silence != UINT32_MAX)
        fw_plant.silence++;
    make_sample();
}

void fw_boot(void)
{
    hal_mock_reset();
    fw_plant = (fw_plant_t){
        .tau_s = 0.002, .k_mN_per_nm = 0.0, .break_mN = 1e12, .noise_state = 12345U,
        .sensor_on = true, .heartbeat_on = true, .silence = 0,
    };
    fw_feed = (hal_sample_t){ 0 };
    ctl_init();
    make_sample(); /* the first tick already finds a sample */
}

void fw_place(double pos_nm)
{
    fw_plant.pos_nm = pos_nm;
    fw_plant.start_nm = pos_nm;
    make_sample(); /* the sample waiting for the first tick: no jump from 0 */
}

void fw_step(void)
{
    hal_mock.ticks++;
    will_return(hal_sample_read, &fw_feed);
    will_return(hal_peer_silence_ticks, fw_plant.silence);
    ctl_tick();
    fw_feed.fresh = false;
    plant_step();
}

void fw_steps(uint32_t n)
{
    while (n--)
        fw_step();
}

bool fw_run_until_state(uint8_t state, uint32_t n)
{
    while (n--) {
        fw_step();
        if (ctl_view()->state == state)
            return true;
    }
    return false;
}

static void push(const struct can_frame *f)
{
    assert_true(hal_mock_rx_push(f));
}

void fw_send_cmd(uint8_t command, int32_t argument)
{
    struct can_frame f;
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = command, .argument = argument,
                                                    .source = PROTO_NODE_HOST });
    push(&f);
}

void fw_send_nmt(uint8_t command, uint8_t node)
{
    struct can_frame f;
    proto_encode_nmt(&f, &(proto_nmt_t){ .command = command, .node = node });
    push(&f);
}

void fw_send_sdo(uint8_t cs, uint16_t index, uint8_t sub, uint32_t data)
{
    struct can_frame f;
    proto_sdo_t m = { .command = cs, .index = index, .subindex = sub, .data = data };
    proto_encode_sdo(&f, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &m);
    push(&f);
}

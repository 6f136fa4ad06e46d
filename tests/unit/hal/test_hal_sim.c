/* test_hal_sim.c - the HAL over CAN: sample, heartbeat, FIFO, drive command; the controller on it in lockstep. */
#include <setjmp.h>              /* for cmocka.h */
#include <stdarg.h>              /* for cmocka.h */
#include <stddef.h>              /* for cmocka.h */
#include <cmocka.h>              /* the test framework */
#include <math.h>                /* floor, exp, fabs */
#include <stdint.h>              /* int32_t */
#include "firmware/controller.h" /* ctl_init, ctl_tick, ctl_view */
#include "proto/proto.h"         /* codec */
#include "hal/can_mem.h"         /* the in-process bus */
#include "hal/hal.h"             /* the interface under test */
#include "hal/hal_sim.h"         /* its CAN implementation */

static can_mem_bus_t bus;
static can_port_t *fw, *plant;

static int setup(void **state)
{
    (void)state;
    can_mem_bus_init(&bus);
    fw = can_mem_port_open(&bus, "fw");
    plant = can_mem_port_open(&bus, "plant");
    hal_sim_attach(fw);
    return 0;
}

static void send_sensor(int32_t enc, int32_t adc, uint8_t inputs, uint8_t seq)
{
    struct can_frame f;
    proto_encode_sensor(&f, &(proto_sensor_t){ .encoder_counts = enc, .adc_counts = adc, .inputs = inputs, .seq = seq });
    assert_int_equal(can_send(plant, &f), CAN_OK);
}

static void send_heartbeat(uint8_t state)
{
    struct can_frame f;
    proto_encode_heartbeat(&f, PROTO_NODE_PLANT, &(proto_heartbeat_t){ .state = state });
    assert_int_equal(can_send(plant, &f), CAN_OK);
}

static void test_sample_is_the_newest_and_fresh_once(void **state)
{
    (void)state;
    hal_sample_t s;
    hal_sample_read(&s);
    assert_false(s.fresh);
    assert_int_equal(hal_ticks(), 0);
    send_sensor(1000, -2000, HAL_IN_ESTOP, 3);
    send_sensor(1001, -2001, 0, 4); /* two in one tick: the newer wins */
    hal_sim_tick();
    assert_int_equal(hal_ticks(), 1);
    hal_sample_read(&s);
    assert_true(s.fresh);
    assert_int_equal(s.encoder_counts, 1001);
    assert_int_equal(s.adc_counts, -2001);
    assert_int_equal(s.inputs, 0);
    assert_int_equal(s.seq, 4);
    hal_sample_read(&s);
    assert_false(s.fresh);                 /* read once */
    assert_int_equal(s.encoder_counts, 1001); /* but still the newest values */
    const hal_sim_stats_t *st = hal_sim_stats();
    assert_int_equal(st->sensor_frames, 2);
    assert_int_equal(st->samples_overwritten, 1);
    send_sensor(1, 1, 0, 8); /* 5, 6, 7 never came */
    hal_sim_tick();
    assert_int_equal(st->seq_gaps, 3);
    send_sensor(1, 1, 0, 9);
    hal_sim_tick();
    assert_int_equal(st->seq_gaps, 3);
}

static void test_peer_silence(void **state)
{
    (void)state;
    hal_sim_tick();
    assert_int_equal(hal_peer_silence_ticks(), UINT32_MAX); /* never heard */
    send_heartbeat(PROTO_HB_BOOTUP);
    hal_sim_tick();
    assert_int_equal(hal_peer_silence_ticks(), 0);
    for (int i = 1; i <= 250; i++) {
        hal_sim_tick();
        assert_int_equal(hal_peer_silence_ticks(), (uint32_t)i);
    }
    send_heartbeat(PROTO_HB_OPERATIONAL);
    hal_sim_tick();
    assert_int_equal(hal_peer_silence_ticks(), 0);
    assert_int_equal(hal_sim_stats()->heartbeats, 2);
}

static void test_malformed_plant_frames_are_dropped(void **state)
{
    (void)state;
    send_sensor(5, 5, 0, 1);
    hal_sim_tick();
    hal_sample_t s;
    hal_sample_read(&s);
    struct can_frame f;
    proto_encode_sensor(&f, &(proto_sensor_t){ .encoder_counts = 99, .adc_counts = 99, .seq = 2 });
    f.can_dlc = 7;
    can_send(plant, &f);
    f.can_dlc = 8;
    f.can_id |= CAN_RTR_FLAG;
    can_send(plant, &f);
    proto_encode_heartbeat(&f, PROTO_NODE_PLANT, &(proto_heartbeat_t){ .state = PROTO_HB_OPERATIONAL });
    f.data[0] = 99; /* no such NMT state */
    can_send(plant, &f);
    f.data[0] = PROTO_HB_OPERATIONAL;
    f.can_dlc = 2;
    can_send(plant, &f);
    hal_sim_tick();
    const hal_sim_stats_t *st = hal_sim_stats();
    assert_int_equal(st->malformed, 4);
    assert_int_equal(st->fifo_frames, 0);                    /* none passed on */
    assert_int_equal(hal_peer_silence_ticks(), UINT32_MAX);  /* no heartbeat counted */
    hal_sample_read(&s);
    assert_false(s.fresh);
    assert_int_equal(s.encoder_counts, 5);
}

static void test_other_frames_go_to_the_fifo_with_overruns(void **state)
{
    (void)state;
    struct can_frame f, got;
    assert_false(hal_can_receive(&got));
    for (int i = 0; i < HAL_SIM_FIFO_LEN + 5; i++) {
        proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = PROTO_CMD_JOG, .argument = i, .source = PROTO_NODE_HOST });
        can_send(plant, &f);
    }
    hal_sim_tick();
    const hal_sim_stats_t *st = hal_sim_stats();
    assert_int_equal(st->fifo_frames, HAL_SIM_FIFO_LEN);
    assert_int_equal(st->fifo_overruns, 5);
    for (int i = 0; i < HAL_SIM_FIFO_LEN; i++) {
        assert_true(hal_can_receive(&got));
        proto_host_cmd_t m;
        assert_int_equal(proto_decode_host_cmd(&got, &m), PROTO_OK);
        assert_int_equal(m.argument, i); /* in order, the oldest kept */
    }
    assert_false(hal_can_receive(&got));
}

static void test_drive_command_and_send(void **state)
{
    (void)state;
    hal_drive_write(83333, true);
    hal_drive_write(-5, false); /* disabled: velocity 0 whatever was asked */
    struct can_frame f;
    proto_drive_cmd_t m;
    assert_int_equal(can_recv(plant, &f), CAN_OK);
    assert_int_equal(proto_decode_drive_cmd(&f, &m), PROTO_OK);
    assert_int_equal(m.velocity_nm_per_s, 83333);
    assert_true(m.enable);
    uint8_t seq0 = m.seq;
    assert_int_equal(can_recv(plant, &f), CAN_OK);
    assert_int_equal(proto_decode_drive_cmd(&f, &m), PROTO_OK);
    assert_int_equal(m.velocity_nm_per_s, 0);
    assert_false(m.enable);
    assert_int_equal(m.seq, (uint8_t)(seq0 + 1));
    struct can_frame bad = { .can_id = 0x123, .can_dlc = 9 };
    assert_false(hal_can_send(&bad));
    assert_int_equal(hal_sim_stats()->tx_failed, 1);
    assert_int_equal(hal_sim_stats()->drive_cmds, 2);
    hal_sim_attach(NULL);
    assert_false(hal_can_send(&f)); /* detached: nothing goes anywhere */
}

/* ---- the controller on hal_sim, with a minimal plant node in this test -------------- */
typedef struct {
    double pos_nm, vel_nm_per_s;
    double cmd_nm_per_s;
    bool enable;
    uint8_t seq;
    uint32_t syncs;
} mini_plant_t;

/* The plant's half of a tick: latch DRIVE_CMD, on SYNC step 1 ms and answer. */
static void mini_plant_process(mini_plant_t *p)
{
    struct can_frame f;
    while (can_recv(plant, &f) == CAN_OK) {
        proto_drive_cmd_t d;
        if (proto_decode_drive_cmd(&f, &d) == PROTO_OK) {
            p->cmd_nm_per_s = d.velocity_nm_per_s;
            p->enable = d.enable;
            continue;
        }
        proto_sync_t s;
        if (proto_decode_sync(&f, &s) != PROTO_OK)
            continue;
        const double tau = 0.002, dt = 0.001, a = exp(-dt / tau);
        double cmd = p->enable ? p->cmd_nm_per_s : 0.0, v0 = p->vel_nm_per_s;
        p->pos_nm += cmd * dt + (v0 - cmd) * tau * (1.0 - a);
        p->vel_nm_per_s = cmd + (v0 - cmd) * a;
        if (p->syncs++ % 100 == 0)
            send_heartbeat(PROTO_HB_OPERATIONAL);
        int32_t enc = (int32_t)floor(p->pos_nm / (5e6 / 1048576.0));
        send_sensor(enc, 215, 0, (uint8_t)(p->seq++ & 0x0FU));
    }
}

static void test_controller_in_lockstep_over_can(void **state)
{
    (void)state;
    mini_plant_t p = { 0 };
    ctl_init();
    struct can_frame f;
    /* the console's part: START (no specimen: the preload never comes, so the
     * crosshead runs at the test speed until we look) */
    for (int t = 0; t < 20; t++) {
        hal_sim_tick();
        ctl_tick();
        mini_plant_process(&p);
    }
    assert_true(ctl_view()->flags & PROTO_FLAG_PEER_OK);
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = PROTO_CMD_START, .source = PROTO_NODE_HOST });
    can_send(plant, &f);
    double pos_a = 0;
    for (int t = 0; t < 62000; t++) {
        hal_sim_tick();
        ctl_tick();
        mini_plant_process(&p);
        if (t == 1999) { /* 60 000 ticks before the end */
            assert_int_equal(ctl_view()->state, PROTO_STATE_PRELOAD);
            pos_a = p.pos_nm;
        }
    }
    /* 60 s at 5 mm/min = 5 mm, on the plant's own (true) position */
    double err = (p.pos_nm - pos_a - 5e6) / 5e6;
    print_message("lockstep over CAN: speed error %.2e over 60 s\n", err);
    assert_true(fabs(err) < 2e-5);
    const hal_sim_stats_t *st = hal_sim_stats();
    assert_int_equal(st->malformed, 0);
    assert_int_equal(st->seq_gaps, 0);
    assert_int_equal(st->fifo_overruns, 0);
    assert_int_equal(ctl_view()->sample_seq_gaps, 0);
    assert_int_equal(ctl_view()->fault_code, 0);
    /* STOP over the bus: HOLD, drive off */
    proto_encode_host_cmd(&f, &(proto_host_cmd_t){ .command = PROTO_CMD_STOP, .source = PROTO_NODE_HOST });
    can_send(plant, &f);
    hal_sim_tick();
    ctl_tick();
    mini_plant_process(&p);
    assert_int_equal(ctl_view()->state, PROTO_STATE_HOLD);
    assert_false(p.enable);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_sample_is_the_newest_and_fresh_once, setup),
        cmocka_unit_test_setup(test_peer_silence, setup),
        cmocka_unit_test_setup(test_malformed_plant_frames_are_dropped, setup),
        cmocka_unit_test_setup(test_other_frames_go_to_the_fifo_with_overruns, setup),
        cmocka_unit_test_setup(test_drive_command_and_send, setup),
        cmocka_unit_test_setup(test_controller_in_lockstep_over_can, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

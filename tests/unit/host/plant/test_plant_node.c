/* test_plant_node.c - the plant's CAN node over the in-process bus, a second port playing the controller. */
#include <setjmp.h>                /* jmp_buf, for cmocka */
#include <stdarg.h>                /* va_list, for cmocka */
#include <stddef.h>                /* size_t, for cmocka */
#include <stdint.h>                /* int32_t, uint8_t */
#include <cmocka.h>                /* test runner and asserts */
#include <math.h>                  /* exp, fabs */
#include <string.h>                /* memset, strstr */
#include "proto/proto.h"           /* the codec, to speak to the node */
#include "hal/can_mem.h"           /* the in-process bus */
#include "hal/hal.h"               /* HAL_IN_* */
#include "host/plant/plant_node.h" /* the unit under test */
#include "tests/test_util.h"       /* assert_close */

/* One bench: bus, the controller's port, the plant and its node. */
typedef struct {
    can_mem_bus_t bus;
    can_port_t *ctl;
    plant_config_t pcfg;
    plant_node_config_t ncfg;
    plant_t plant;
    plant_node_t node;
    uint8_t sync_counter;
    uint8_t drive_seq;
} bench_t;

static bench_t b; /* large (the bus queues): static, re-initialised per test */

static void bench_configure(hparams_t *hp)
{
    int32_t fw[PARAM_COUNT];
    for (int i = 0; i < PARAM_COUNT; i++)
        fw[i] = param_table[i].def;
    char err[200] = "";
    assert_int_equal(plant_config_from_params(&b.pcfg, hp, fw, err, sizeof err), 0);
    assert_int_equal(plant_node_config_from_params(&b.ncfg, hp, err, sizeof err), 0);
}

static void bench_start(void)
{
    can_mem_bus_init(&b.bus);
    b.ctl = can_mem_port_open(&b.bus, "controller");
    can_port_t *pp = can_mem_port_open(&b.bus, "plant");
    plant_init(&b.plant, &b.pcfg, NULL);
    plant_node_init(&b.node, pp, &b.plant, &b.ncfg);
    b.sync_counter = 0;
    b.drive_seq = 0;
}

static int setup(void **state)
{
    (void)state;
    memset(&b, 0, sizeof b);
    hparams_t hp;
    hparams_defaults(&hp);
    bench_configure(&hp);
    bench_start();
    return 0;
}

static void send_frame(const struct can_frame *f)
{
    assert_int_equal(can_send(b.ctl, f), CAN_OK);
}

static void send_drive(int32_t v_nm_s, bool enable)
{
    struct can_frame f;
    proto_encode_drive_cmd(&f, &(proto_drive_cmd_t){ v_nm_s, enable, b.drive_seq++ });
    send_frame(&f);
}

static void send_sync(void)
{
    b.sync_counter = b.sync_counter >= PROTO_SYNC_COUNTER_MAX ? 1 : b.sync_counter + 1;
    struct can_frame f;
    proto_encode_sync(&f, &(proto_sync_t){ b.sync_counter });
    send_frame(&f);
}

/* What the node sent since the last call, sorted by kind. */
typedef struct {
    int sensors, heartbeats, others;
    proto_sensor_t sensor;     /* the last one */
    proto_heartbeat_t heartbeat;
} seen_t;

static seen_t drain(void)
{
    seen_t s = { 0 };
    struct can_frame f;
    while (can_recv(b.ctl, &f) == CAN_OK) {
        if (proto_decode_sensor(&f, &s.sensor) == PROTO_OK)
            s.sensors++;
        else if (proto_decode_heartbeat(&f, PROTO_NODE_PLANT, &s.heartbeat) == PROTO_OK)
            s.heartbeats++;
        else
            s.others++;
    }
    return s;
}

/* One controller tick: drive command (optional), SYNC, then the plant. */
static seen_t tick(bool command, int32_t v_nm_s, bool enable)
{
    if (command)
        send_drive(v_nm_s, enable);
    send_sync();
    assert_int_equal(plant_node_process(&b.node), 1);
    return drain();
}

static void bootup_comes_first(void **state)
{
    (void)state;
    assert_int_equal(plant_node_process(&b.node), 0);
    seen_t s = drain();
    assert_int_equal(s.heartbeats, 1);
    assert_int_equal(s.heartbeat.state, PROTO_HB_BOOTUP);
    assert_int_equal(s.sensors + s.others, 0);
    assert_int_equal(plant_node_process(&b.node), 0); /* only once */
    assert_int_equal(drain().heartbeats, 0);
}

/* Each SYNC: one step of exactly 1 ms and one SENSOR with the sample and the
 * next seq modulo 16. */
static void sync_gives_one_sensor_with_seq(void **state)
{
    (void)state;
    plant_node_process(&b.node);
    drain();
    for (int i = 1; i <= 40; i++) {
        seen_t s = tick(true, 0, false);
        assert_int_equal(s.sensors, 1);
        assert_int_equal(s.sensor.seq, (i - 1) % 16);
        const plant_sensors_t *ps = plant_sensors(&b.plant);
        assert_int_equal(s.sensor.adc_counts, ps->adc_counts);
        assert_int_equal(s.sensor.encoder_counts, ps->encoder_counts);
        assert_int_equal(s.sensor.inputs, ps->inputs);
        assert_close(plant_truth(&b.plant)->time_s, i * 1e-3, 1e-12);
    }
    assert_int_equal(plant_node_stats(&b.node)->syncs, 40);
    assert_int_equal(plant_node_stats(&b.node)->sensor_tx, 40);
    assert_int_equal(plant_node_stats(&b.node)->malformed, 0);
}

/* Several SYNCs waiting: one step each, in order, each with its own SENSOR. */
static void queued_syncs_step_in_order(void **state)
{
    (void)state;
    for (int i = 0; i < 5; i++) {
        send_drive(5000000, true); /* 5 mm/s */
        send_sync();
    }
    assert_int_equal(plant_node_process(&b.node), 5);
    struct can_frame f;
    int seq = 0;
    while (can_recv(b.ctl, &f) == CAN_OK) {
        proto_sensor_t m;
        if (proto_decode_sensor(&f, &m) == PROTO_OK)
            assert_int_equal(m.seq, seq++);
    }
    assert_int_equal(seq, 5);
    assert_close(plant_truth(&b.plant)->time_s, 5e-3, 1e-12);
}

/* The command is latched and applied at the SYNC: the crosshead follows the
 * drive's first-order response to it, timed in SYNCs. */
static void drive_cmd_is_applied_at_sync(void **state)
{
    (void)state;
    send_drive(83333, true); /* 5 mm/min */
    assert_int_equal(plant_node_process(&b.node), 0);
    assert_close(plant_truth(&b.plant)->position_m, 0.0, 0.0);
    assert_int_equal(plant_node_stats(&b.node)->drive_cmds, 1);
    const double vc = 83333e-9, tau = b.pcfg.drive.time_constant_s;
    send_sync();
    plant_node_process(&b.node);
    for (int i = 2; i <= 100; i++)
        tick(true, 83333, true);
    double t = 0.1;
    assert_close(plant_truth(&b.plant)->position_m, vc * (t - tau * (1.0 - exp(-t / tau))), 1e-15);
    assert_true(plant_truth(&b.plant)->drive_enabled);
}

/* Malformed DRIVE_CMDs (short, long, remote request) are counted, dropped,
 * and command nothing: the drive stays disabled. */
static void malformed_drive_cmd_is_counted_and_ignored(void **state)
{
    (void)state;
    struct can_frame good;
    proto_encode_drive_cmd(&good, &(proto_drive_cmd_t){ 1000000, true, 0 });
    struct can_frame bad[3] = { good, good, good };
    bad[0].can_dlc = 5;
    bad[1].can_dlc = 8;
    bad[2].can_id |= CAN_RTR_FLAG;
    for (int round = 0; round < 20; round++) {
        send_frame(&bad[round % 3]);
        tick(false, 0, false);
    }
    assert_int_equal(plant_node_stats(&b.node)->malformed, 20);
    assert_int_equal(plant_node_stats(&b.node)->drive_cmds, 0);
    assert_false(plant_truth(&b.plant)->drive_enabled);
    assert_close(plant_truth(&b.plant)->position_m, 0.0, 0.0);
}

/* A malformed SYNC (no counter, counter 0, too long) steps nothing. */
static void malformed_sync_is_counted_and_ignored(void **state)
{
    (void)state;
    struct can_frame f;
    proto_encode_sync(&f, &(proto_sync_t){ 1 });
    struct can_frame bad[3] = { f, f, f };
    bad[0].can_dlc = 0;
    bad[1].data[0] = 0;
    bad[2].can_dlc = 2;
    for (int i = 0; i < 3; i++)
        send_frame(&bad[i]);
    assert_int_equal(plant_node_process(&b.node), 0);
    seen_t s = drain();
    assert_int_equal(s.sensors, 0);
    assert_int_equal(plant_node_stats(&b.node)->malformed, 3);
    assert_int_equal(plant_node_stats(&b.node)->syncs, 0);
    assert_close(plant_truth(&b.plant)->time_s, 0.0, 0.0);
}

/* Other nodes' frames, 29-bit ids and error frames are skipped, not counted. */
static void other_traffic_is_ignored(void **state)
{
    (void)state;
    struct can_frame f;
    proto_encode_telem_force(&f, &(proto_telem_force_t){ 5, 1, 2, 4 });
    send_frame(&f);
    proto_encode_drive_cmd(&f, &(proto_drive_cmd_t){ 1000000, true, 0 });
    f.can_id |= CAN_EFF_FLAG; /* extended id 0x202: someone else's */
    send_frame(&f);
    f.can_id = CAN_ERR_FLAG | 0x004U;
    send_frame(&f);
    tick(false, 0, false);
    assert_int_equal(plant_node_stats(&b.node)->malformed, 0);
    assert_int_equal(plant_node_stats(&b.node)->drive_cmds, 0);
    assert_int_equal(plant_node_stats(&b.node)->frames_rx, 4);
    assert_false(plant_truth(&b.plant)->drive_enabled);
}

/* No DRIVE_CMD for the watchdog's 3 SYNCs: the drive disables itself and the
 * next SENSOR says so; enable = false resets it. */
static void watchdog_disables_the_drive(void **state)
{
    (void)state;
    for (int i = 0; i < 50; i++)
        tick(true, 1000000, true);
    assert_true(plant_truth(&b.plant)->drive_enabled);
    seen_t s = tick(false, 0, false);
    assert_int_equal(s.sensor.inputs & HAL_IN_DRIVE_FAULT, 0);
    s = tick(false, 0, false);
    assert_int_equal(s.sensor.inputs & HAL_IN_DRIVE_FAULT, 0);
    assert_true(plant_truth(&b.plant)->drive_enabled);
    s = tick(false, 0, false);
    assert_int_equal(s.sensor.inputs & HAL_IN_DRIVE_FAULT, HAL_IN_DRIVE_FAULT);
    assert_false(plant_truth(&b.plant)->drive_enabled);
    for (int i = 0; i < 5; i++)
        tick(false, 0, false);
    assert_close(plant_truth(&b.plant)->velocity_m_per_s, 0.0, 0.0);
    /* enable alone does not clear it; enable = false does */
    s = tick(true, 1000000, true);
    assert_int_equal(s.sensor.inputs & HAL_IN_DRIVE_FAULT, HAL_IN_DRIVE_FAULT);
    s = tick(true, 0, false);
    assert_int_equal(s.sensor.inputs & HAL_IN_DRIVE_FAULT, 0);
    tick(true, 1000000, true);
    assert_true(plant_truth(&b.plant)->drive_enabled);
    /* malformed commands do not feed it */
    struct can_frame f;
    proto_encode_drive_cmd(&f, &(proto_drive_cmd_t){ 1000000, true, 0 });
    f.can_dlc = 4;
    for (int i = 1; i <= 3; i++) {
        send_frame(&f);
        s = tick(false, 0, false);
        assert_int_equal((s.sensor.inputs & HAL_IN_DRIVE_FAULT) != 0, i == 3);
    }
    assert_int_equal(plant_node_stats(&b.node)->malformed, 3);
}

/* Heartbeat: boot-up, then "operational" every plant_heartbeat_ms SYNCs. */
static void heartbeat_period(void **state)
{
    (void)state;
    const uint32_t periods[] = { 100, 7 };
    for (size_t k = 0; k < 2; k++) {
        hparams_t hp;
        hparams_defaults(&hp);
        hp.v[HPARAM_PLANT_HEARTBEAT_MS] = periods[k];
        bench_configure(&hp);
        bench_start();
        plant_node_process(&b.node);
        assert_int_equal(drain().heartbeat.state, PROTO_HB_BOOTUP);
        for (uint32_t i = 1; i <= 350; i++) {
            seen_t s = tick(true, 0, false);
            assert_int_equal(s.heartbeats, i % periods[k] == 0);
            if (s.heartbeats)
                assert_int_equal(s.heartbeat.state, PROTO_HB_OPERATIONAL);
        }
        assert_int_equal(plant_node_stats(&b.node)->heartbeat_tx, 1 + 350 / periods[k]);
    }
}

/* Heartbeat stops at 0.25 s: the ones at 100 and 200 ms go out, none after;
 * sensor frames stop at 10 ms: samples 1..9 ms go out, the physics goes on. */
static void frame_stop_faults(void **state)
{
    (void)state;
    hparams_t hp;
    hparams_defaults(&hp);
    hp.v[HPARAM_FAULT_HEARTBEAT_STOP_AT_S] = 0.25;
    hp.v[HPARAM_FAULT_SENSOR_STOP_AT_S] = 0.010;
    bench_configure(&hp);
    bench_start();
    plant_node_process(&b.node);
    assert_int_equal(drain().heartbeats, 1); /* boot-up at 0 */
    int hb = 0;
    for (int i = 1; i <= 600; i++) {
        seen_t s = tick(true, 83333, true);
        assert_int_equal(s.sensors, i < 10);
        hb += s.heartbeats;
        if (s.heartbeats)
            assert_true(i < 250);
    }
    assert_int_equal(hb, 2);
    assert_close(plant_truth(&b.plant)->time_s, 0.6, 1e-12);
    assert_true(plant_truth(&b.plant)->position_m > 0.0);
}

/* A heartbeat stopped from 0 s never sends its boot-up either. */
static void heartbeat_stop_at_zero_is_silent(void **state)
{
    (void)state;
    hparams_t hp;
    hparams_defaults(&hp);
    hp.v[HPARAM_FAULT_HEARTBEAT_STOP_AT_S] = 0.0;
    bench_configure(&hp);
    bench_start();
    plant_node_process(&b.node);
    int hb = drain().heartbeats;
    for (int i = 0; i < 300; i++)
        hb += tick(true, 0, false).heartbeats;
    assert_int_equal(hb, 0);
}

/* The counters of the controller's streams: a skipped SYNC counter value or
 * DRIVE_CMD seq is counted (and still acted on). */
static void stream_gaps_are_counted(void **state)
{
    (void)state;
    tick(true, 0, false);
    tick(true, 0, false);
    b.sync_counter += 2; /* lose two SYNCs */
    b.drive_seq += 1;    /* and one DRIVE_CMD */
    tick(true, 0, false);
    assert_int_equal(plant_node_stats(&b.node)->sync_counter_gaps, 1);
    assert_int_equal(plant_node_stats(&b.node)->drive_seq_gaps, 1);
    assert_int_equal(plant_node_stats(&b.node)->syncs, 3);
    /* the SYNC counter wraps 240 -> 1 without a gap */
    b.sync_counter = PROTO_SYNC_COUNTER_MAX - 1;
    tick(true, 0, false);
    tick(true, 0, false);
    tick(true, 0, false);
    assert_int_equal(plant_node_stats(&b.node)->sync_counter_gaps, 2);
}

static void node_config_refuses_bad_values(void **state)
{
    (void)state;
    hparams_t hp;
    hparams_defaults(&hp);
    plant_node_config_t c;
    char err[200] = "";
    hp.v[HPARAM_PLANT_HEARTBEAT_MS] = 100.5;
    assert_int_equal(plant_node_config_from_params(&c, &hp, err, sizeof err), -1);
    assert_non_null(strstr(err, "plant_heartbeat_ms"));
    hp.v[HPARAM_PLANT_HEARTBEAT_MS] = 0.0;
    assert_int_equal(plant_node_config_from_params(&c, &hp, err, sizeof err), -1);
    hparams_defaults(&hp);
    hp.v[HPARAM_FAULT_SENSOR_STOP_AT_S] = -3.0;
    assert_int_equal(plant_node_config_from_params(&c, &hp, err, sizeof err), -1);
    assert_non_null(strstr(err, "fault_sensor_stop_at_s"));
}


/* Corrupted SENSOR frames in [10 ms, 15 ms): mode 1 sends them 7 bytes long
 * (they fail to decode, the 5 samples are lost to the controller); mode 2
 * sends whole frames whose values are out of range (the ADC at its positive
 * rail, the encoder 2^30 counts on). Before and after, good samples. */
static void sensor_corruption(void **state)
{
    (void)state;
    for (int mode = 1; mode <= 2; mode++) {
        hparams_t hp;
        hparams_defaults(&hp);
        hp.v[HPARAM_FAULT_SENSOR_CORRUPT_AT_S] = 0.010;
        hp.v[HPARAM_FAULT_SENSOR_CORRUPT_MS] = 5;
        hp.v[HPARAM_FAULT_SENSOR_CORRUPT_MODE] = mode;
        bench_configure(&hp);
        bench_start();
        plant_node_process(&b.node);
        drain();
        int good = 0, bad = 0;
        for (int i = 1; i <= 30; i++) {
            seen_t s = tick(true, 83333, true);
            const bool corrupt = i >= 10 && i < 15;
            if (mode == 1) {
                assert_int_equal(s.sensors, !corrupt);
                assert_int_equal(s.others, corrupt);
            } else {
                assert_int_equal(s.sensors, 1);
                const plant_sensors_t *truth = plant_sensors(&b.plant);
                if (corrupt) {
                    assert_int_equal(s.sensor.adc_counts, 8388607);
                    assert_int_equal((int64_t)s.sensor.encoder_counts - truth->encoder_counts, 1 << 30);
                } else {
                    assert_int_equal(s.sensor.encoder_counts, truth->encoder_counts);
                }
            }
            good += !corrupt;
            bad += corrupt;
        }
        assert_int_equal(plant_node_stats(&b.node)->sensor_corrupted, 5);
        assert_int_equal(good, 25);
        assert_int_equal(bad, 5);
    }
    hparams_t hp;
    hparams_defaults(&hp);
    hp.v[HPARAM_FAULT_SENSOR_CORRUPT_MODE] = 3;
    char err[200] = "";
    assert_int_equal(plant_node_config_from_params(&b.ncfg, &hp, err, sizeof err), -1);
    assert_non_null(strstr(err, "fault_sensor_corrupt_mode"));
}

/* Without SYNCs the machine goes on: plant_node_advance steps the physics on
 * the last command (one that came without its SYNC too), sends no SENSOR,
 * keeps the heartbeat on time; with the commands gone, the drive's watchdog
 * (3 ms) disables it and the crosshead stops. */
static void machine_goes_on_without_sync(void **state)
{
    (void)state;
    plant_node_process(&b.node);
    drain();
    for (int i = 1; i <= 50; i++)
        tick(true, 83333, true);
    double x0 = plant_truth(&b.plant)->position_m;
    send_drive(83333, true); /* its SYNC is lost */
    assert_int_equal(plant_node_process(&b.node), 0);
    int hb = 0, sensors = 0;
    for (int i = 51; i <= 300; i++) {
        plant_node_advance(&b.node);
        seen_t s = drain();
        hb += s.heartbeats;
        sensors += s.sensors;
    }
    assert_int_equal(sensors, 0);
    assert_int_equal(hb, 3); /* at 100, 200 and 300 ms: the heartbeat's own timer */
    assert_int_equal(plant_node_stats(&b.node)->ticks_without_sync, 250);
    const plant_truth_t *t = plant_truth(&b.plant);
    assert_close(t->time_s, 0.300, 1e-12);
    assert_true(t->watchdog_fault);
    assert_false(t->drive_enabled);
    assert_close(t->velocity_m_per_s, 0.0, 0.0);
    /* it moved on for the watchdog's 3 ms and its braking, not for 250 ms */
    assert_true(t->position_m > x0 && t->position_m < x0 + 83333e-9 * 0.010);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(bootup_comes_first, setup),
        cmocka_unit_test_setup(sync_gives_one_sensor_with_seq, setup),
        cmocka_unit_test_setup(queued_syncs_step_in_order, setup),
        cmocka_unit_test_setup(drive_cmd_is_applied_at_sync, setup),
        cmocka_unit_test_setup(malformed_drive_cmd_is_counted_and_ignored, setup),
        cmocka_unit_test_setup(malformed_sync_is_counted_and_ignored, setup),
        cmocka_unit_test_setup(other_traffic_is_ignored, setup),
        cmocka_unit_test_setup(watchdog_disables_the_drive, setup),
        cmocka_unit_test_setup(heartbeat_period, setup),
        cmocka_unit_test_setup(frame_stop_faults, setup),
        cmocka_unit_test_setup(heartbeat_stop_at_zero_is_silent, setup),
        cmocka_unit_test_setup(stream_gaps_are_counted, setup),
        cmocka_unit_test_setup(node_config_refuses_bad_values, setup),
        cmocka_unit_test_setup(sensor_corruption, setup),
        cmocka_unit_test_setup(machine_goes_on_without_sync, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

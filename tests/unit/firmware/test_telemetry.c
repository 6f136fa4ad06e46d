/* test_telemetry.c - SYNC counter, telemetry samples, STATUS and result set; their order on the bus. */
#include <setjmp.h>                 /* for cmocka.h */
#include <stdarg.h>                 /* for cmocka.h */
#include <stddef.h>                 /* for cmocka.h */
#include <cmocka.h>                 /* the test framework */
#include <stdint.h>                 /* uint32_t */
#include "firmware/controller.h"    /* ctl_view */
#include "proto/proto.h"            /* codec */
#include "firmware/telemetry.h"     /* under test */
#include "tests/mocks/fw_harness.h" /* the controller on the mocked HAL */
#include "tests/mocks/hal_mock.h"   /* hal_mock */

static void test_sync_counter_runs_1_to_240(void **state)
{
    (void)state;
    tele_t t;
    tele_init(&t, &(tele_cfg_t){ .period_ticks = 2 }, 0);
    struct can_frame f;
    for (uint32_t i = 0; i < 1000; i++) {
        tele_sync(&t, &f);
        proto_sync_t m;
        assert_int_equal(proto_decode_sync(&f, &m), PROTO_OK);
        assert_int_equal(m.counter, i % 240 + 1);
    }
}

static void test_samples_every_period_with_counters(void **state)
{
    (void)state;
    tele_t t;
    tele_init(&t, &(tele_cfg_t){ .period_ticks = 3 }, 65530);
    struct can_frame ff, fm;
    tele_sample_t s = { .force_mN = -1234, .position_nm = 5678, .extension_nm = 90, .state = PROTO_STATE_PULL };
    uint32_t sent = 0;
    for (uint32_t now = 65530; now < 65530 + 3 * 300; now++) {
        if (!tele_sample(&t, now, &s, &ff, &fm))
            continue;
        proto_telem_force_t mf;
        proto_telem_motion_t mm;
        assert_int_equal(proto_decode_telem_force(&ff, &mf), PROTO_OK);
        assert_int_equal(proto_decode_telem_motion(&fm, &mm), PROTO_OK);
        assert_int_equal((now - 65530) % 3, 0);
        assert_int_equal(mf.time_ms, now % 65536); /* wraps with the tick */
        assert_int_equal(mf.seq, sent % 256);
        assert_int_equal(mf.force_mN, -1234);
        assert_int_equal(mf.state, PROTO_STATE_PULL);
        assert_int_equal(mm.position_nm, 5678);
        assert_int_equal(mm.extension_nm, 90);
        sent++;
    }
    assert_int_equal(sent, 300);
}

static void test_status_on_change_and_every_100_ms(void **state)
{
    (void)state;
    tele_t t;
    tele_init(&t, &(tele_cfg_t){ .period_ticks = 1 }, 0);
    struct can_frame f;
    proto_status_t st = { .state = PROTO_STATE_IDLE, .flags = PROTO_FLAG_PEER_OK };
    uint32_t sent_at[20], n = 0;
    for (uint32_t now = 0; now < 350; now++) {
        st.tick = now;
        if (now == 150)
            st.flags |= PROTO_FLAG_TARED;
        if (now == 151)
            st.state = PROTO_STATE_TARE;
        if (now == 152)
            st.fault_code = PROTO_EMCY_ESTOP;
        if (tele_status(&t, now, &st, &f)) {
            proto_status_t m;
            assert_int_equal(proto_decode_status(&f, &m), PROTO_OK);
            assert_int_equal(m.tick, now);
            sent_at[n++] = now;
        }
    }
    const uint32_t want[] = { 0, 100, 150, 151, 152, 252 };
    assert_int_equal(n, 6);
    assert_memory_equal(sent_at, want, sizeof want);
}

static void test_result_set_one_frame_per_call(void **state)
{
    (void)state;
    tele_t t;
    tele_init(&t, &(tele_cfg_t){ .period_ticks = 1 }, 0);
    analysis_result_t res[PROTO_RES_COUNT];
    for (int i = 0; i < PROTO_RES_COUNT; i++)
        res[i] = (analysis_result_t){ .value = 1000 * i - 5, .method = PROTO_METHOD_MAXIMUM, .quality = 1 };
    struct can_frame f;
    assert_false(tele_results_next(&t, res, &f)); /* nothing queued */
    tele_results_begin(&t, 7);
    for (int i = 0; i < PROTO_RES_COUNT; i++) {
        assert_true(tele_results_next(&t, res, &f));
        proto_result_t m;
        assert_int_equal(proto_decode_result(&f, &m), PROTO_OK);
        assert_int_equal(m.index, i);
        assert_int_equal(m.value, 1000 * i - 5);
        assert_int_equal(m.total, PROTO_RES_COUNT);
        assert_int_equal(m.set_seq, 7);
        if (i == 5 && t.sets_sent == 0) {
            tele_results_begin(&t, 7); /* asked again mid-set: starts over */
            i = -1;
            t.sets_sent = 1;
        }
    }
    assert_false(tele_results_next(&t, res, &f));
}

/* Through the controller: SYNC every tick, TELEM_FORCE directly followed by
 * TELEM_MOTION, SYNC before the telemetry of its tick. */
static void test_order_on_the_bus(void **state)
{
    (void)state;
    fw_boot();
    fw_steps(5);
    hal_mock_tx_clear();
    fw_steps(1000);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_SYNC, NULL), 1000);
    assert_int_equal(hal_mock_tx_count(PROTO_ID_TELEM_FORCE, NULL), 500); /* TELEMETRY_PERIOD_MS = 2 */
    assert_int_equal(hal_mock_tx_count(PROTO_ID_TELEM_MOTION, NULL), 500);
    uint8_t last_seq = 0;
    int forces = 0;
    for (uint32_t i = 0; i < hal_mock.tx_count; i++) {
        const struct can_frame *f = &hal_mock.tx[i];
        if (f->can_id != PROTO_ID_TELEM_FORCE)
            continue;
        assert_true(i + 1 < hal_mock.tx_count);
        assert_int_equal(hal_mock.tx[i + 1].can_id, PROTO_ID_TELEM_MOTION);
        assert_true(i > 0);
        assert_int_equal(hal_mock.tx[i - 1].can_id, PROTO_ID_SYNC);
        proto_telem_force_t m;
        proto_decode_telem_force(f, &m);
        if (forces++)
            assert_int_equal(m.seq, (uint8_t)(last_seq + 1));
        last_seq = m.seq;
    }
    /* STATUS: at least every 100 ms */
    assert_in_range(hal_mock_tx_count(PROTO_ID_STATUS, NULL), 10, 11);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sync_counter_runs_1_to_240),
        cmocka_unit_test(test_samples_every_period_with_counters),
        cmocka_unit_test(test_status_on_change_and_every_100_ms),
        cmocka_unit_test(test_result_set_one_frame_per_call),
        cmocka_unit_test(test_order_on_the_bus),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_paced.c - the paced clock's bookkeeping with made-up times (no
 * clock is read, nothing is timed): percentiles against a sorted reference,
 * missed deadlines, deadlines that never drift. */
#include <sched.h>              /* sched_getscheduler, SCHED_OTHER */
#include <setjmp.h>             /* jmp_buf, for cmocka */
#include <stdarg.h>             /* va_list, for cmocka */
#include <stddef.h>             /* size_t, for cmocka */
#include <stdint.h>             /* int64_t */
#include <stdlib.h>             /* qsort */
#include <cmocka.h>             /* the test framework */
#include "host/common/paced.h"  /* the unit under test */

static uint64_t lcg = 42;
static uint32_t rnd(void)
{
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return (uint32_t)(lcg >> 33);
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The reference: sort, take the nearest rank, round up to the whole us above. */
static int64_t ref_percentile_us(const int64_t *sorted, size_t n, uint32_t pct)
{
    size_t rank = (n * pct + 99) / 100; /* 1-based */
    return sorted[rank - 1] / 1000 + 1;
}

static void test_percentiles_match_sorted_reference(void **state)
{
    (void)state;
    enum { N = 60000 };
    static int64_t v[N];
    static paced_hist_t h;
    paced_hist_init(&h);
    for (size_t i = 0; i < N; i++) {
        /* mostly a few us, a tail out to 900 us, like a loaded scheduler */
        uint32_t r = rnd();
        v[i] = (r % 100 < 97) ? (int64_t)(r % 30000) : (int64_t)(r % 900000);
        paced_hist_add(&h, v[i]);
    }
    qsort(v, N, sizeof v[0], cmp_i64);
    const uint32_t pcts[] = { 1, 50, 90, 99, 100 };
    for (size_t i = 0; i < sizeof pcts / sizeof pcts[0]; i++)
        assert_int_equal(paced_hist_percentile_us(&h, pcts[i]), ref_percentile_us(v, N, pcts[i]));
    paced_summary_t s;
    paced_hist_summary(&h, &s);
    assert_int_equal(s.count, N);
    assert_int_equal(s.p99_us, ref_percentile_us(v, N, 99));
    assert_int_equal(s.max_us, (v[N - 1] + 999) / 1000);
    assert_int_equal(h.max_ns, v[N - 1]);
}

static void test_overflow_bucket_and_edges(void **state)
{
    (void)state;
    paced_hist_t h;
    paced_hist_init(&h);
    assert_int_equal(paced_hist_percentile_us(&h, 99), 0); /* empty */
    paced_hist_add(&h, -5);                                /* counts as 0 */
    assert_int_equal(paced_hist_percentile_us(&h, 50), 1);
    for (int i = 0; i < 9; i++)
        paced_hist_add(&h, 7000000); /* 7 ms, beyond the buckets */
    /* 90 % of 10 values lie in the overflow bucket: the max bounds them */
    assert_int_equal(paced_hist_percentile_us(&h, 50), 7000);
    assert_int_equal(paced_hist_percentile_us(&h, 10), 1);
    assert_int_equal(paced_hist_percentile_us(&h, 0), 0);
    assert_int_equal(paced_hist_percentile_us(&h, 101), 0);
}

static void test_deadlines_do_not_drift(void **state)
{
    (void)state;
    const int64_t period = 1000000, t0 = 5000000000LL;
    paced_t p;
    paced_init(&p, period, t0);
    assert_int_equal(p.next_ns, t0 + period);
    int64_t worst = 0;
    for (int i = 0; i < 10000; i++) {
        /* woken 0..199 us late: each tick is on time, none missed */
        int64_t late = (int64_t)(rnd() % 200000);
        paced_tick_t t = paced_account(&p, p.next_ns + late);
        assert_int_equal(t.missed, 0);
        assert_int_equal(t.late_ns, late);
        if (late > worst)
            worst = late;
    }
    /* every deadline is start + n periods, whatever the lateness was */
    assert_int_equal(p.next_ns, t0 + 10001 * period);
    assert_int_equal(p.ticks, 10000);
    assert_int_equal(p.missed, 0);
    assert_int_equal(p.lateness.max_ns, worst);
}

static void test_late_wakeups_miss_deadlines(void **state)
{
    (void)state;
    const int64_t period = 1000000;
    paced_t p;
    paced_init(&p, period, 0);
    paced_tick_t t = paced_account(&p, period + 3 * period + period / 2); /* 3.5 periods late */
    assert_int_equal(t.missed, 3);
    assert_int_equal(p.missed, 3);
    assert_int_equal(p.next_ns, 5 * period); /* the first deadline still ahead */
    t = paced_account(&p, 5 * period + 10);
    assert_int_equal(t.missed, 0);
    assert_int_equal(t.late_ns, 10);
    t = paced_account(&p, 6 * period - 1); /* early (a made-up time): not late */
    assert_int_equal(t.late_ns, 0);
    assert_int_equal(p.ticks, 3);
    assert_int_equal(p.missed, 3);
}

static void test_rt_leave_restores_the_scheduler(void **state)
{
    (void)state;
    paced_rt_t rt;
    paced_rt_enter(&rt, 10);
    /* granted or not (root only), the answer is explained */
    assert_true(rt.fifo || rt.fifo_errno != 0);
    assert_true(rt.locked || rt.lock_errno != 0);
    paced_rt_leave(&rt);
    assert_int_equal(sched_getscheduler(0), SCHED_OTHER);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_percentiles_match_sorted_reference),
        cmocka_unit_test(test_overflow_bucket_and_edges),
        cmocka_unit_test(test_deadlines_do_not_drift),
        cmocka_unit_test(test_late_wakeups_miss_deadlines),
        cmocka_unit_test(test_rt_leave_restores_the_scheduler),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

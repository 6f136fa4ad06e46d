/* test_settings.c - `--set KEY=VALUE` at the edges of a key's range: what is
 * stored is the value after rounding to the stored unit, so it is that value
 * that must lie in the range (fuzz/fuzz_cli found preload_n=1000000.0005
 * stored as max + 1). */
#include <setjmp.h>               /* jmp_buf, for cmocka */
#include <stdarg.h>               /* va_list, for cmocka */
#include <stddef.h>               /* size_t, for cmocka */
#include <stdint.h>               /* int32_t */
#include <cmocka.h>               /* the test framework */
#include "host/common/settings.h" /* the unit under test */

static int assign(settings_t *s, const char *kv)
{
    char err[512];
    err[0] = '\0';
    const int rc = settings_assign(s, kv, err, sizeof err);
    if (rc != 0)
        assert_true(err[0] != '\0'); /* a refusal says why */
    return rc;
}

static void test_edges_of_a_stored_range(void **state)
{
    (void)state;
    static settings_t s;
    settings_defaults(&s);
    const param_desc_t *d = &param_table[PARAM_PRELOAD_MN];
    /* preload_n: 0 .. 1000000 N, stored in mN */
    assert_int_equal(assign(&s, "preload_n=1000000"), 0);
    assert_int_equal(s.fw[PARAM_PRELOAD_MN], d->max);
    assert_int_equal(assign(&s, "preload_n=1000000.0005"), -1); /* max + 0.5 stored units */
    assert_int_equal(assign(&s, "preload_n=1000000.001"), -1);
    assert_int_equal(assign(&s, "preload_n=-0.0005"), -1);      /* min - 0.5 */
    assert_int_equal(assign(&s, "preload_n=0"), 0);
    assert_int_equal(s.fw[PARAM_PRELOAD_MN], d->min);
    assert_int_equal(assign(&s, "preload_n=1e999"), -1);
    assert_int_equal(assign(&s, "preload_n=1e300"), -1);       /* stored would be inf */
    /* travel_min_mm: -2000 .. 0 mm, stored in nm */
    assert_int_equal(assign(&s, "travel_min_mm=-2000.0000005"), -1);
    assert_int_equal(assign(&s, "travel_min_mm=-2000"), 0);
    assert_int_equal(s.fw[PARAM_TRAVEL_MIN_NM], param_table[PARAM_TRAVEL_MIN_NM].min);
}

/* Every key, at each end of its range and half a stored unit beyond it. */
static void test_every_key_stays_in_range(void **state)
{
    (void)state;
    static settings_t s;
    for (int i = 0; i < PARAM_COUNT; i++) {
        const param_desc_t *d = &param_table[i];
        const double ends[4] = { d->min, d->max, d->min - 0.5, d->max + 0.5 };
        for (int k = 0; k < 4; k++) {
            char kv[160];
            snprintf(kv, sizeof kv, "%s=%.17g", d->key, ends[k] / d->scale);
            settings_defaults(&s);
            if (assign(&s, kv) == 0) {
                if (s.fw[i] < d->min || s.fw[i] > d->max)
                    fail_msg("%s stored as %d, outside %d..%d", kv, (int)s.fw[i], (int)d->min, (int)d->max);
            } else if (k < 2) {
                fail_msg("%s (an end of the range) refused", kv);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edges_of_a_stored_range),
        cmocka_unit_test(test_every_key_stays_in_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

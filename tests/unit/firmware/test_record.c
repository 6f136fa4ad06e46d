/* test_record.c - the decimated record's pair merge: each merged point is the
 * pair's mean rounded to nearest, halves to even, for either sign (record.c's
 * mean2, against rint() of the exact mean in double). */
#include <setjmp.h>          /* for cmocka.h */
#include <stdarg.h>          /* for cmocka.h */
#include <stddef.h>          /* for cmocka.h */
#include <cmocka.h>          /* the test framework */
#include <math.h>            /* rint: the default rounding, halves to even */
#include <stdint.h>          /* int32_t, int64_t */
#include "firmware/record.h" /* under test */

/* A record whose head never freezes and whose force unit is 1 mN (f_shift 0):
 * the 256th point merges the whole record into 128 pairs. */
static void fill_and_merge(rec_t *r, int32_t (*ext)(int), int32_t (*force)(int))
{
    rec_init(r, INT32_MAX, (int64_t)1 << 29);
    assert_int_equal(r->f_shift, 0);
    for (int i = 0; i < REC_POINTS; i++)
        rec_add(r, ext(i), force(i));
    assert_int_equal(r->count, REC_POINTS / 2);
    assert_int_equal(r->shift, 1);
}

static int32_t ext_odd_steps(int i) { return 3 * i - 401; }           /* odd pair sums: every mean a half */
static int32_t force_mixed(int i) { return (i % 7) * 5 - 17 - i / 2; } /* both signs, halves and not */
static int32_t ext_extreme(int i) { return i % 2 ? INT32_MAX - i : INT32_MIN + i; }
static int32_t force_extreme(int i) { return i < 128 ? INT32_MIN + 2 * i + 1 : INT32_MAX - 2 * i; }

static void check_pairs(const rec_t *r, int32_t (*ext)(int), int32_t (*force)(int))
{
    for (int i = 0; i < REC_POINTS / 2; i++) {
        double want_x = rint(((double)ext(2 * i) + ext(2 * i + 1)) / 2.0);
        double want_f = rint(((double)force(2 * i) + force(2 * i + 1)) / 2.0);
        assert_int_equal(r->pt[i].ext_nm, (int32_t)want_x);
        assert_int_equal(r->pt[i].force, (int32_t)want_f);
    }
}

/* Each case: the points' extension and force, then the first merged point
 * worked out by hand. */
static void test_merge_rounds_halves_to_even(void **state)
{
    (void)state;
    static rec_t r;
    struct {
        int32_t (*ext)(int), (*force)(int);
        int32_t ext0_nm, force0;
    } cases[] = {
        /* (-401 + -398) / 2 = -399.5 -> -400; (-17 + -12) / 2 = -14.5 -> -14 */
        { ext_odd_steps, force_mixed, -400, -14 },
        /* INT32_MIN + INT32_MAX - 1 = -2: the mean -1; (INT32_MIN + 1 + INT32_MIN + 3) / 2 */
        { ext_extreme, force_extreme, -1, INT32_MIN + 2 },
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        fill_and_merge(&r, cases[k].ext, cases[k].force);
        check_pairs(&r, cases[k].ext, cases[k].force);
        assert_int_equal(r.pt[0].ext_nm, cases[k].ext0_nm);
        assert_int_equal(r.pt[0].force, cases[k].force0);
    }
    /* (-395 + -392) / 2 = -393.5 -> -394 */
    fill_and_merge(&r, ext_odd_steps, force_mixed);
    assert_int_equal(r.pt[1].ext_nm, -394);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_merge_rounds_halves_to_even),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_util.h - helpers the CMocka tests share (CMocka 1.1 compares floats only). */
#ifndef TEST_UTIL_H
#define TEST_UTIL_H

#include <math.h>  /* fabs, isfinite */
#include <stdio.h> /* snprintf */

/* |a - b| <= tol in double precision, with both values in the failure message. */
#define assert_near(a, b, tol)                                                              \
    do {                                                                                    \
        double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);                      \
        if (!(isfinite(a_) && isfinite(b_) && fabs(a_ - b_) <= t_))                         \
            fail_msg("%s = %.17g, %s = %.17g: differ by %.3g > %.3g", #a, a_, #b, b_,        \
                     fabs(a_ - b_), t_);                                                    \
    } while (0)

/* The same check by the name the plant, specimen and DEM tests call it (each
 * had its own copy, which failed where assert_near fails: |a - b| > tol or NaN). */
#define assert_close(a, b, tol) assert_near((a), (b), (tol))

/* |a - b| <= rel * |b| */
#define assert_rel(a, b, rel) assert_near((a), (b), fabs((double)(b)) * (double)(rel))

#endif /* TEST_UTIL_H */

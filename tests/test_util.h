/* test_util.h - helpers the CMocka tests share (CMocka 1.1 compares floats only).
 *
 * tests/ (tests/README.md): unit/ the CMocka unit tests, in the folder of the
 * source they test (unit/firmware/, unit/hal/, unit/proto/, unit/dem_core/,
 * unit/host/<room>/), the folder also being the link group; integration/ the
 * whole machine (lockstep runs, the CLI, the golden record); interop/ the
 * nodes as processes over UDP and python-can; uml/ SocketCAN in a
 * User-Mode-Linux guest; cross/ aarch64 under qemu; golden/ the recorded
 * outputs test_golden.sh compares; mocks/ the HAL mock and harness of the
 * firmware tests.
 *
 * One test alone, from the repository root: the binary of tests/X/test_y.c is
 * build/tests/X/test_y, e.g. make build/tests/unit/firmware/test_motion &&
 * build/tests/unit/firmware/test_motion. Include this after <cmocka.h>. */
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

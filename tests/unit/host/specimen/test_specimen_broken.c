/* test_specimen_broken.c - a specimen that has broken stays broken, for every kind:
 * pulled at 5 mm/min until it breaks, held, then taken back to where it started,
 * it never carries tension again (the halves may touch in compression). */
#include <stdarg.h>                         /* cmocka */
#include <stddef.h>                         /* cmocka */
#include <setjmp.h>                         /* cmocka */
#include <cmocka.h>
#include <stdio.h>                          /* fopen */
#include <stdlib.h>                         /* mkstemp */
#include <string.h>                         /* strcpy */
#include <unistd.h>                         /* unlink */
#include <math.h>                           /* fabs */
#include "host/common/settings.h"           /* settings_defaults */
#include "host/specimen/specimen_factory.h" /* specimen_create */

#define TICK_S 1e-3
#define SPEED_M_PER_S (5e-3 / 60.0)

typedef struct {
    double peak_n;           /* the largest force on the way out */
    double break_m;          /* elongation when broken() first said so */
    double tension_out_n;    /* the largest force once broken, still going out */
    double tension_back_n;   /* the largest force on the way back */
    double turn_n;           /* the force where the grips turned back */
    double tension_late_n;   /* the largest force over the second half of the way back */
    long ticks_to_break;
} outcome_t;

/* Out at 5 mm/min until broken (at most max_s) and the force below a fifth of
 * the peak, 20 um further, then back to zero at the same speed; every tick's
 * force is looked at. */
static outcome_t pull_break_return(specimen_t *sp, double max_s)
{
    outcome_t o = { 0 };
    double u = 0.0;
    long t = 0;
    for (; t < (long)(max_s / TICK_S) && !sp->ops->broken(sp); t++) {
        u += SPEED_M_PER_S * TICK_S;
        double f = sp->ops->step(sp, u, TICK_S);
        o.peak_n = f > o.peak_n ? f : o.peak_n;
    }
    assert_true(sp->ops->broken(sp));
    o.ticks_to_break = t;
    o.break_m = u;
    /* On until the force is below a fifth of the peak, where the controller
     * calls it broken (break_threshold_pct); a DEM specimen reports its
     * fracture when the crack starts, and the crack takes some travel to run. */
    for (double f = o.peak_n; f >= 0.2 * o.peak_n && t < (long)(max_s / TICK_S); t++) {
        u += SPEED_M_PER_S * TICK_S;
        f = sp->ops->step(sp, u, TICK_S);
    }
    const double far_m = u + 20e-6;
    while (u < far_m) {
        u += SPEED_M_PER_S * TICK_S;
        double f = sp->ops->step(sp, u, TICK_S);
        o.tension_out_n = f > o.tension_out_n ? f : o.tension_out_n;
        o.turn_n = f;
    }
    while (u > 0.0) {
        u -= SPEED_M_PER_S * TICK_S;
        double f = sp->ops->step(sp, u > 0.0 ? u : 0.0, TICK_S);
        o.tension_back_n = f > o.tension_back_n ? f : o.tension_back_n;
        if (u < 0.5 * o.break_m)
            o.tension_late_n = f > o.tension_late_n ? f : o.tension_late_n;
        assert_true(sp->ops->broken(sp));
        assert_true(sp->ops->stiffness(sp) >= 0.0);
    }
    return o;
}

static specimen_t *make(const char *name)
{
    static settings_t s;
    settings_defaults(&s);
    char err[256];
    specimen_t *sp = specimen_create(name, &s, 1, err, sizeof err);
    if (sp == NULL)
        fail_msg("%s: %s", name, err);
    return sp;
}

static void test_elastic_stays_broken(void **state)
{
    (void)state;
    specimen_t *sp = make("elastic");
    outcome_t o = pull_break_return(sp, 60.0);
    print_message("elastic: peak %.3f N, broken at %.4f mm, tension after %.3g N out, %.3g N back\n",
                  o.peak_n, o.break_m * 1e3, o.tension_out_n, o.tension_back_n);
    assert_true(o.peak_n > 1.0);
    assert_true(o.tension_out_n == 0.0 && o.tension_back_n == 0.0);
    sp->ops->destroy(sp);
}

/* A brittle curve as a rig records one: linear to 10.896 N, then down to zero
 * over 2.5 um in a few samples. Turned back inside that fall (as the firmware
 * does once it has seen the break), it must not climb the curve again. */
static void test_csv_stays_broken_turned_back_inside_the_fall(void **state)
{
    (void)state;
    char path[64];
    strcpy(path, "/tmp/test_broken_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fputs("elongation_mm,force_n\n", fp);
    for (int i = 0; i <= 100; i++) /* 0.8 mm to the peak */
        fprintf(fp, "%.6f,%.6f\n", 0.008 * i, 10.896 * i / 100.0);
    /* the fall, with a noisy tail as a rig records it */
    fputs("0.8005,9.0\n0.8010,6.0\n0.8015,3.0\n0.8025,0.05\n0.8030,0.0\n0.8035,0.02\n0.8040,0.01\n", fp);
    fclose(fp);
    char name[80];
    snprintf(name, sizeof name, "csv:%s", path);

    /* Out only into the fall (90 % of the peak) and back: the crack has run. */
    specimen_t *sp = make(name);
    double u = 0.0, peak = 0.0, after = 0.0;
    while (u < 0.8003e-3) {
        u += SPEED_M_PER_S * TICK_S;
        double f = sp->ops->step(sp, u, TICK_S);
        peak = f > peak ? f : peak;
    }
    while (u > 0.0) {
        u -= SPEED_M_PER_S * TICK_S;
        double f = sp->ops->step(sp, u > 0.0 ? u : 0.0, TICK_S);
        after = f > after ? f : after;
    }
    print_message("csv turned back in the fall: peak %.3f N, tension on the way back %.3g N\n", peak, after);
    assert_true(peak > 10.8);
    assert_true(sp->ops->broken(sp));
    assert_true(after == 0.0);
    sp->ops->destroy(sp);

    /* Out through the whole fall and back. */
    sp = make(name);
    outcome_t o = pull_break_return(sp, 60.0);
    print_message("csv: peak %.3f N, broken at %.4f mm, tension after %.3g N out, %.3g N back\n", o.peak_n,
                  o.break_m * 1e3, o.tension_out_n, o.tension_back_n);
    assert_true(o.break_m <= 0.8041e-3);
    assert_true(o.tension_out_n == 0.0 && o.tension_back_n == 0.0);
    sp->ops->destroy(sp);

    /* Turned back before the peak: not broken, and it unloads along the curve. */
    sp = make(name);
    u = 0.0;
    while (u < 0.4e-3) {
        u += SPEED_M_PER_S * TICK_S;
        sp->ops->step(sp, u, TICK_S);
    }
    double f_back = sp->ops->step(sp, 0.2e-3, TICK_S);
    assert_false(sp->ops->broken(sp));
    assert_true(fabs(f_back - 10.896 * 0.2 / 0.8) < 1e-9);
    sp->ops->destroy(sp);
    unlink(path);
}

/* The DEM's broken bonds do not heal: back at the start, the halves may press
 * on each other, but tension is gone (a ligament of contact bonds may carry
 * a little after the crack has started, while the grips are still going out). */
static void test_dem_stays_broken(void **state)
{
    (void)state;
    specimen_t *sp = make("dem");
    outcome_t o = pull_break_return(sp, 30.0);
    print_message("dem: peak %.3f N, broken at %.4f mm after %ld ticks, tension after %.3g N out, "
                  "%.3g N back\n",
                  o.peak_n, o.break_m * 1e3, o.ticks_to_break, o.tension_out_n, o.tension_back_n);
    assert_true(o.peak_n > 5.0);
    print_message("dem: force at the turn %.3g N, the second half of the way back at most %.3g N\n", o.turn_n,
                  o.tension_late_n);
    /* Once below a fifth of the peak, it only falls on the way out. */
    assert_true(o.tension_out_n < 0.2 * o.peak_n);
    /* What is left unloads as the grips come back; it never climbs again. Over
     * the second half of the way back the crack's faces, which touch and rub,
     * hold no more than a few thousandths of the peak (measured: 0.18 %, the
     * default specimen, seed 1). */
    assert_true(o.tension_back_n <= (o.turn_n > 0.0 ? o.turn_n : 0.0) + 0.005 * o.peak_n);
    assert_true(o.tension_late_n <= 0.005 * o.peak_n);
    sp->ops->destroy(sp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elastic_stays_broken),
        cmocka_unit_test(test_csv_stays_broken_turned_back_inside_the_fall),
        cmocka_unit_test(test_dem_stays_broken),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

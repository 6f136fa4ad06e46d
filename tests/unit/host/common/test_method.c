/* test_method.c - host/common/method.c: a method file loads whole or not at all,
 * its keys keep a --set's value, and method_write() reads back to the same
 * settings for every key of both tables (not only the method's). */
#include <setjmp.h>               /* jmp_buf, for cmocka */
#include <stdarg.h>               /* va_list, for cmocka */
#include <stddef.h>               /* size_t, for cmocka */
#include <stdint.h>               /* int32_t */
#include <cmocka.h>               /* test runner and asserts */
#include <stdio.h>                /* fopen, fprintf */
#include <stdlib.h>               /* mkstemp */
#include <string.h>               /* memcmp, strstr */
#include <unistd.h>               /* close, unlink */
#include "host/common/method.h"   /* method_* */
#include "host/common/settings.h" /* settings_* */

static char path[64];

static void write_file(const char *text)
{
    strcpy(path, "/tmp/test_method_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
}

static void test_loads_keys_of_both_tables(void **state)
{
    (void)state;
    static settings_t s;
    settings_defaults(&s);
    char err[512];
    write_file("# lab method\n  speed_mm_per_min=7.5  # faster\nneck_width_mm = 4\t\ndem_friction = 0.25\n");
    assert_int_equal(method_load(&s, path, err, sizeof err), 0);
    assert_int_equal(s.fw[PARAM_SPEED_UM_PER_MIN], 7500);
    assert_int_equal(s.fw[PARAM_NECK_WIDTH_UM], 4000);
    assert_true(s.hp.v[HPARAM_DEM_FRICTION] == 0.25);
    assert_true(s.fw_set[PARAM_SPEED_UM_PER_MIN] && s.fw_from_method[PARAM_SPEED_UM_PER_MIN]);
    assert_true(s.hp_from_method[HPARAM_DEM_FRICTION]);
    assert_false(s.fw_set[PARAM_PRELOAD_MN]); /* a key left out keeps its default, unset */
    assert_string_equal(s.method_file, path);
    /* a --set afterwards takes the key over */
    assert_int_equal(settings_assign(&s, "speed_mm_per_min=9", err, sizeof err), 0);
    assert_false(s.fw_from_method[PARAM_SPEED_UM_PER_MIN]);
    unlink(path);
}

static void test_set_before_keeps_its_value(void **state)
{
    (void)state;
    static settings_t s;
    settings_defaults(&s);
    char err[512];
    assert_int_equal(settings_assign(&s, "speed_mm_per_min=3", err, sizeof err), 0);
    write_file("speed_mm_per_min = 7\npreload_n = 0.5\n");
    assert_int_equal(method_load(&s, path, err, sizeof err), 0);
    assert_int_equal(s.fw[PARAM_SPEED_UM_PER_MIN], 3000);
    assert_false(s.fw_from_method[PARAM_SPEED_UM_PER_MIN]);
    assert_int_equal(s.fw[PARAM_PRELOAD_MN], 500);
    unlink(path);
}

/* A bad line anywhere leaves every byte of the settings as it was. */
static void test_bad_line_changes_nothing(void **state)
{
    (void)state;
    static const struct {
        const char *text, *message;
    } cases[] = {
        { "speed_mm_per_min = 7\npreload_n = 1\nno_such = 1\n", ":3: unknown key 'no_such'" },
        { "speed_mm_per_min = 7\nspeed_mm_per_min = 7\n", ":2: speed_mm_per_min is set again (first on line 1)" },
        { "speed_mm_per_min = 7\ntare_ms = 0\n", ":2: tare_ms: 0 ms is outside 1..10000 ms" },
        { "dem_friction = 1e999\n", ":1: dem_friction: '1e999' is not a number" },
        { "speed_mm_per_min = 7\n\n\njunk\n", ":4: expected KEY = VALUE, got 'junk'" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        static settings_t s, before;
        settings_defaults(&s);
        char err[512];
        assert_int_equal(settings_assign(&s, "thickness_mm=3", err, sizeof err), 0);
        before = s;
        write_file(cases[i].text);
        assert_int_equal(method_load(&s, path, err, sizeof err), -1);
        if (!strstr(err, cases[i].message))
            fail_msg("case %zu: '%s' lacks '%s'", i, err, cases[i].message);
        assert_true(strncmp(err, path, strlen(path)) == 0);
        assert_memory_equal(&s, &before, sizeof s);
        unlink(path);
    }
}

/* Every key of both tables set to a value other than its default (the
 * middle of its range, rounded to what the key keeps): written, read back,
 * the same values. */
static void test_write_reads_back_every_key(void **state)
{
    (void)state;
    static settings_t s, back;
    settings_defaults(&s);
    char err[512], text[128];
    for (int i = 0; i < PARAM_COUNT; i++) {
        const param_desc_t *d = &param_table[i];
        int32_t v = (int32_t)(d->min + ((int64_t)d->max - d->min) / 3);
        if (v == d->def)
            v = v == d->max ? v - 1 : v + 1;
        s.fw[i] = v;
        s.fw_set[i] = true;
    }
    for (int i = 0; i < HPARAM_COUNT; i++) {
        const hparam_desc_t *d = &hparam_table[i];
        s.hp.v[i] = d->min + (d->max - d->min) / 3.0; /* not a short decimal: the text must be exact */
        s.hp_set[i] = true;
    }
    strcpy(path, "/tmp/test_method_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    method_write(fp, &s);
    fclose(fp);
    settings_defaults(&back);
    if (method_load(&back, path, err, sizeof err) != 0)
        fail_msg("%s", err);
    for (int i = 0; i < PARAM_COUNT; i++)
        if (back.fw[i] != s.fw[i])
            fail_msg("%s: wrote %d, read %d", param_table[i].key, s.fw[i], back.fw[i]);
    for (int i = 0; i < HPARAM_COUNT; i++) {
        if (back.hp.v[i] != s.hp.v[i]) {
            settings_value_text(&s, hparam_table[i].key, text, sizeof text);
            fail_msg("%s: wrote %.17g as '%s', read %.17g", hparam_table[i].key, s.hp.v[i], text, back.hp.v[i]);
        }
        assert_true(back.hp_from_method[i]);
    }
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_loads_keys_of_both_tables),
        cmocka_unit_test(test_set_before_keeps_its_value),
        cmocka_unit_test(test_bad_line_changes_nothing),
        cmocka_unit_test(test_write_reads_back_every_key),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_material.c - host/specimen/specimen_material.c: a material file written
 * by material_write reads back to the same DEM keys (every one, bit for bit
 * through %.9g of values that have nine digits), a key the user set wins, a
 * key the file leaves out takes the default preset's, and a preset's name
 * still names the preset. */
#include <setjmp.h>                          /* jmp_buf, for cmocka */
#include <stdarg.h>                          /* va_list, for cmocka */
#include <stddef.h>                          /* size_t, for cmocka */
#include <stdint.h>                          /* for cmocka */
#include <cmocka.h>                          /* test runner and asserts */
#include <stdbool.h>                         /* bool */
#include <stdio.h>                           /* fopen */
#include <stdlib.h>                          /* mkstemp */
#include <string.h>                          /* memset */
#include <unistd.h>                          /* unlink */
#include "host/specimen/specimen_dem.h"      /* specimen_dem_preset_apply */
#include "host/specimen/specimen_material.h" /* material_* */

static char path[64];

static FILE *new_file(void)
{
    strcpy(path, "/tmp/test_material_XXXXXX");
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    assert_non_null(fp);
    return fp;
}

static void test_round_trip(void **state)
{
    (void)state;
    hparams_t a, b;
    hparams_defaults(&a);
    char err[512];
    assert_int_equal(specimen_dem_preset_apply("dry", &a, NULL, err, sizeof err), 0);
    a.v[HPARAM_DEM_KN_N_PER_M] = 28012.8859;
    a.v[HPARAM_DEM_NBOND_N] = 0.976256006;
    FILE *fp = new_file();
    material_write(fp, &a, "a test");
    fclose(fp);
    hparams_defaults(&b);
    assert_int_equal(material_apply(path, &b, NULL, err, sizeof err), 0);
    for (int id = 0; id < HPARAM_COUNT; id++)
        if (material_key((hparam_id_t)id) && a.v[id] != b.v[id])
            fail_msg("%s: wrote %.17g, read %.17g", hparam_table[id].key, a.v[id], b.v[id]);
    /* a key the user set is kept */
    bool user[HPARAM_COUNT] = { false };
    hparams_defaults(&b);
    b.v[HPARAM_DEM_KN_N_PER_M] = 1234;
    user[HPARAM_DEM_KN_N_PER_M] = true;
    assert_int_equal(material_apply(path, &b, user, err, sizeof err), 0);
    assert_true(b.v[HPARAM_DEM_KN_N_PER_M] == 1234);
    assert_true(b.v[HPARAM_DEM_NBOND_N] == 0.976256006);
    unlink(path);
}

static void test_partial_file_and_presets(void **state)
{
    (void)state;
    FILE *fp = new_file();
    fputs("# only the bonds\nvalue,key\n0.5,dem_nbond_n\n\n", fp); /* columns in any order, a blank line */
    fclose(fp);
    hparams_t p, fresh;
    hparams_defaults(&p);
    hparams_defaults(&fresh);
    char err[512];
    assert_int_equal(specimen_dem_preset_apply("", &fresh, NULL, err, sizeof err), 0);
    assert_int_equal(material_apply(path, &p, NULL, err, sizeof err), 0);
    assert_true(p.v[HPARAM_DEM_NBOND_N] == 0.5);
    assert_true(p.v[HPARAM_DEM_KN_N_PER_M] == fresh.v[HPARAM_DEM_KN_N_PER_M]);
    unlink(path);
    /* a preset's name is the preset, a missing file is an error that says both */
    hparams_defaults(&p);
    assert_int_equal(material_apply("model1", &p, NULL, err, sizeof err), 0);
    assert_true(p.v[HPARAM_DEM_KN_N_PER_M] == 1.5e6);
    assert_int_equal(material_apply("nosuch", &p, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown DEM preset 'nosuch'"));
    assert_int_equal(material_apply("/nonexistent/x.csv", &p, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "/nonexistent/x.csv"));
    /* a file that fails leaves p as it was */
    fp = new_file();
    fputs("key,value\ndem_nbond_n,0.7\ndem_kn_n_per_m,-1\n", fp);
    fclose(fp);
    hparams_defaults(&p);
    const hparams_t before = p;
    assert_int_equal(material_apply(path, &p, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "line 3: dem_kn_n_per_m: -1 N/m is outside"));
    assert_memory_equal(&p, &before, sizeof p);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_partial_file_and_presets),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

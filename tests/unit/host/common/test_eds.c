/* test_eds.c - docs/tensile.eds, read back by a reader of the test's own, is firmware/params.def.
 *
 * The EDS (CiA 306) is what CANopen tools read to know a device's object
 * dictionary. Parsed here as the INI file it is (sections, KEY=VALUE, keys
 * without case, ';' comments), every object is compared with param_table:
 * index, subindex 0 (a VAR), INTEGER32, rw, default, limits, factor, unit,
 * stored unit, meaning; and nothing else is in it. That the committed file is
 * what `tensile eds` writes now is tests/integration/test_cli.sh's check. */
#include <setjmp.h>              /* jmp_buf, for cmocka */
#include <stdarg.h>              /* va_list, for cmocka */
#include <stddef.h>              /* size_t, for cmocka */
#include <stdint.h>              /* int32_t */
#include <cmocka.h>              /* test runner and asserts */
#include <ctype.h>               /* isxdigit, tolower */
#include <stdio.h>               /* fopen, fgets, snprintf */
#include <stdlib.h>              /* strtol, strtod, getenv */
#include <string.h>              /* strcmp, strlen, strchr */
#include <strings.h>             /* strcasecmp */
#include "firmware/params.h"     /* param_table: the one table */
#include "host/common/od.h"      /* od_stored_unit */
#include "tests/test_util.h"     /* assert_near */

#define MAX_ENTRIES 2048

typedef struct {
    char section[32];
    char key[48];
    char value[256];
} eds_entry_t;

static eds_entry_t eds[MAX_ENTRIES];
static int eds_count;

static const char *eds_path(void)
{
    const char *p = getenv("TENSILE_EDS");
    return p ? p : "docs/tensile.eds";
}

static void trim(char *s)
{
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = '\0';
    size_t lead = strspn(s, " \t");
    memmove(s, s + lead, strlen(s + lead) + 1);
}

static int parse_eds(void **state)
{
    (void)state;
    FILE *f = fopen(eds_path(), "r");
    if (f == NULL) {
        fprintf(stderr, "test_eds: cannot read %s (`build/tensile eds --out docs/tensile.eds` writes it)\n",
                eds_path());
        return -1;
    }
    char line[512], section[32] = "";
    eds_count = 0;
    while (fgets(line, sizeof line, f)) {
        trim(line);
        if (line[0] == '\0' || line[0] == ';')
            continue;
        if (line[0] == '[') {
            char *end = strchr(line, ']');
            if (end == NULL || end[1] != '\0' || (size_t)(end - line - 1) >= sizeof section) {
                fclose(f);
                return -1;
            }
            *end = '\0';
            snprintf(section, sizeof section, "%.31s", line + 1);
            continue;
        }
        char *eq = strchr(line, '=');
        if (eq == NULL || section[0] == '\0' || eds_count == MAX_ENTRIES) {
            fclose(f);
            return -1;
        }
        *eq = '\0';
        eds_entry_t *e = &eds[eds_count++];
        if (strlen(line) >= sizeof e->key || strlen(eq + 1) >= sizeof e->value) {
            fclose(f);
            return -1;
        }
        snprintf(e->section, sizeof e->section, "%.31s", section);
        snprintf(e->key, sizeof e->key, "%.47s", line);
        trim(e->key);
        snprintf(e->value, sizeof e->value, "%.255s", eq + 1);
        trim(e->value);
    }
    fclose(f);
    return 0;
}

/* The value of KEY in SECTION (both without case), or NULL. A key given twice fails. */
static const char *eds_get(const char *section, const char *key)
{
    const char *found = NULL;
    for (int i = 0; i < eds_count; i++) {
        if (strcasecmp(eds[i].section, section) != 0 || strcasecmp(eds[i].key, key) != 0)
            continue;
        if (found != NULL)
            fail_msg("[%s] %s twice", section, key);
        found = eds[i].value;
    }
    return found;
}

static const char *eds_need(const char *section, const char *key)
{
    const char *v = eds_get(section, key);
    if (v == NULL)
        fail_msg("[%s] has no %s", section, key);
    return v;
}

/* CiA 306 numbers: decimal, or 0x hexadecimal. */
static long eds_number(const char *section, const char *key)
{
    const char *v = eds_need(section, key);
    char *end;
    long n = strtol(v, &end, 0);
    if (end == v || *end != '\0')
        fail_msg("[%s] %s=%s is not a number", section, key, v);
    return n;
}

static bool is_object_section(const char *s)
{
    /* "2070" (an object) or "2070sub1" (its subindex 1) */
    for (int i = 0; i < 4; i++)
        if (!isxdigit((unsigned char)s[i]))
            return false;
    return s[4] == '\0' || strncasecmp(s + 4, "sub", 3) == 0;
}

static void test_file_and_device_info(void **state)
{
    (void)state;
    assert_string_equal(eds_need("FileInfo", "EDSVersion"), "4.0");
    assert_string_equal(eds_need("FileInfo", "FileName"), "tensile.eds");
    assert_non_null(eds_get("DeviceInfo", "ProductName"));
    /* the predefined connection set the controller uses: RPDO1, TPDO1..4 */
    assert_int_equal(eds_number("DeviceInfo", "NrOfRXPDO"), 1);
    assert_int_equal(eds_number("DeviceInfo", "NrOfTXPDO"), 4);
    assert_int_equal(eds_number("DeviceInfo", "BaudRate_1000"), 1);
    /* the comment lines are all there */
    long lines = eds_number("Comments", "Lines");
    for (long i = 1; i <= lines; i++) {
        char key[32];
        snprintf(key, sizeof key, "Line%ld", i);
        assert_non_null(eds_get("Comments", key));
    }
}

/* Every parameter is an object, in the table's order, and nothing else is. */
static void test_every_parameter_is_an_object_and_nothing_else(void **state)
{
    (void)state;
    assert_int_equal(eds_number("MandatoryObjects", "SupportedObjects"), 0);
    assert_int_equal(eds_number("OptionalObjects", "SupportedObjects"), 0);
    assert_int_equal(eds_number("ManufacturerObjects", "SupportedObjects"), PARAM_COUNT);
    for (int i = 0; i < PARAM_COUNT; i++) {
        char n[16], want[16];
        snprintf(n, sizeof n, "%d", i + 1);
        snprintf(want, sizeof want, "0x%04X", (unsigned)param_table[i].od_index);
        assert_string_equal(eds_need("ManufacturerObjects", n), want);
    }
    int objects = 0;
    for (int i = 0; i < eds_count; i++) {
        if (!is_object_section(eds[i].section) || strcasecmp(eds[i].key, "ParameterName") != 0)
            continue;
        objects++;
        /* no subindex sections: every object is a VAR at subindex 0 */
        assert_int_equal(strlen(eds[i].section), 4);
        long index = strtol(eds[i].section, NULL, 16);
        assert_true(param_find_od((uint16_t)index) < PARAM_COUNT);
    }
    assert_int_equal(objects, PARAM_COUNT);
}

/* Each object as the table has it. */
static void test_objects_round_trip(void **state)
{
    (void)state;
    for (int i = 0; i < PARAM_COUNT; i++) {
        const param_desc_t *d = &param_table[i];
        char sec[8];
        snprintf(sec, sizeof sec, "%04X", (unsigned)d->od_index);
        assert_string_equal(eds_need(sec, "ParameterName"), d->key);
        assert_int_equal(eds_number(sec, "ObjectType"), 0x7);  /* VAR: subindex 0 */
        assert_int_equal(eds_number(sec, "DataType"), 0x0004); /* INTEGER32 */
        assert_string_equal(eds_need(sec, "AccessType"), "rw");
        assert_int_equal(eds_number(sec, "PDOMapping"), 0);
        assert_int_equal(eds_number(sec, "DefaultValue"), d->def);
        assert_int_equal(eds_number(sec, "LowLimit"), d->min);
        assert_int_equal(eds_number(sec, "HighLimit"), d->max);
        /* the value in the key's unit is the stored integer * Factor */
        assert_near(strtod(eds_need(sec, "Factor"), NULL) * d->scale, 1.0, 1e-12);
        assert_string_equal(eds_need(sec, "Unit"), d->unit);
        assert_string_equal(eds_need(sec, "StoredUnit"), od_stored_unit((param_id_t)i));
        char want[320];
        snprintf(want, sizeof want, "%s%s", d->help,
                 d->access == PARAM_IDLE ? " (written in IDLE only, SDO abort 0x08000022 otherwise)" : "");
        assert_string_equal(eds_need(sec, "Description"), want);
        /* the stored unit is the key's unit where the scale is 1 */
        if (d->scale == 1)
            assert_string_equal(od_stored_unit((param_id_t)i), d->unit);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_file_and_device_info),
        cmocka_unit_test(test_every_parameter_is_an_object_and_nothing_else),
        cmocka_unit_test(test_objects_round_trip),
    };
    return cmocka_run_group_tests(tests, parse_eds, NULL);
}

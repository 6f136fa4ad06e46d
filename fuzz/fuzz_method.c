/* fuzz_method.c - the test-method file reader (host/common/method.c) on any bytes.
 *
 * The input is a method file's content, read through a memfd (no disk). The
 * rules: a file is taken whole or not at all, so a refused one leaves the
 * settings byte for byte as they were and says why ("FILE:LINE: ..." or
 * "FILE: ..."); a taken one leaves every key in its range (settings_check
 * passes), and what method_write() writes of it loads back to the same
 * values (a saved method round-trips). */
#define _GNU_SOURCE /* memfd_create, for fuzz_file.h: before the first header */
#include <stdint.h>             /* uint8_t */
#include <stdio.h>              /* snprintf, fmemopen */
#include <stdlib.h>             /* abort */
#include <string.h>             /* memcmp */
#include <unistd.h>             /* close */
#include "fuzz/fuzz_file.h"       /* fuzz_as_file */
#include "host/common/method.h" /* method_load, method_write */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static settings_t given, loaded, again;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64], err[512] = "";
    int fd = fuzz_as_file(data, size, path, sizeof path);
    if (fd < 0)
        return 0;
    settings_defaults(&given);
    loaded = given;
    int rc = method_load(&loaded, path, err, sizeof err);
    close(fd);
    if (rc != 0) {
        if (err[0] == '\0' || memcmp(&loaded, &given, sizeof given) != 0)
            abort(); /* refused: said why, changed nothing */
        return 0;
    }
    for (int i = 0; i < PARAM_COUNT; i++) /* every key in its range */
        if (loaded.fw[i] < param_table[i].min || loaded.fw[i] > param_table[i].max)
            abort();
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (!(loaded.hp.v[i] >= hparam_table[i].min && loaded.hp.v[i] <= hparam_table[i].max))
            abort();
    /* the round trip: write it, load it into fresh defaults, same values */
    static char text[1 << 16];
    FILE *mem = fmemopen(text, sizeof text, "w");
    if (mem == NULL)
        return 0;
    method_write(mem, &loaded);
    long len = ftell(mem);
    fclose(mem);
    if (len <= 0 || (size_t)len >= sizeof text)
        return 0;
    fd = fuzz_as_file((const uint8_t *)text, (size_t)len, path, sizeof path);
    if (fd < 0)
        return 0;
    settings_defaults(&again);
    rc = method_load(&again, path, err, sizeof err);
    close(fd);
    if (rc != 0)
        abort(); /* what method_write() wrote must load */
    for (int i = 0; i < PARAM_COUNT; i++)
        if (again.fw[i] != loaded.fw[i])
            abort();
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (again.hp.v[i] != loaded.hp.v[i])
            abort();
    return 0;
}

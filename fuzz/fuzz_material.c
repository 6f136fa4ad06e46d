/* fuzz_material.c - the DEM material file reader (host/specimen/specimen_material.c) on any bytes.
 *
 * The input is a material file's content (CSV, libcsv), through a memfd. A
 * refused file says why and leaves the keys byte for byte as they were; a
 * taken one leaves every DEM key within its range, and what material_write()
 * writes of it reads back to the same values. */
#define _GNU_SOURCE /* memfd_create, for fuzz_file.h: before the first header */
#include <stdint.h>                          /* uint8_t */
#include <stdio.h>                           /* snprintf, fmemopen */
#include <stdlib.h>                          /* abort */
#include <string.h>                          /* memcmp */
#include <unistd.h>                          /* close */
#include "fuzz/fuzz_file.h"                    /* fuzz_as_file */
#include "host/specimen/specimen_material.h" /* material_apply, material_write */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The presets live with the DEM specimen (specimen_dem.c, the DEM core
 * behind it); the file reader needs only "no such preset" for a path and the
 * default preset's values under a file: the defaults of the key table, which
 * are the default preset's (dem_params.def). */
int specimen_dem_preset_apply(const char *preset, hparams_t *p, const bool *user_set, char *err, size_t err_len);
int specimen_dem_preset_apply(const char *preset, hparams_t *p, const bool *user_set, char *err, size_t err_len)
{
    (void)user_set;
    if (preset[0] != '\0') {
        snprintf(err, err_len, "no preset '%s'", preset);
        return -1;
    }
    hparams_t d;
    hparams_defaults(&d);
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (material_key((hparam_id_t)i))
            p->v[i] = d.v[i];
    return 0;
}

static hparams_t given, taken, again;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64], err[512] = "";
    int fd = fuzz_as_file(data, size, path, sizeof path);
    if (fd < 0)
        return 0;
    hparams_defaults(&given);
    taken = given;
    int rc = material_apply(path, &taken, NULL, err, sizeof err);
    close(fd);
    if (rc != 0) {
        if (err[0] == '\0' || memcmp(&taken, &given, sizeof given) != 0)
            abort(); /* refused: says why, changes nothing */
        return 0;
    }
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (!(taken.v[i] >= hparam_table[i].min && taken.v[i] <= hparam_table[i].max))
            abort();
    static char text[1 << 16];
    FILE *mem = fmemopen(text, sizeof text, "w");
    if (mem == NULL)
        return 0;
    material_write(mem, &taken, "fuzz");
    long len = ftell(mem);
    fclose(mem);
    if (len <= 0 || (size_t)len >= sizeof text)
        return 0;
    fd = fuzz_as_file((const uint8_t *)text, (size_t)len, path, sizeof path);
    if (fd < 0)
        return 0;
    hparams_defaults(&again);
    if (material_apply(path, &again, NULL, err, sizeof err) != 0)
        abort(); /* what material_write() wrote must read */
    close(fd);
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (material_key((hparam_id_t)i) && again.v[i] != taken.v[i])
            abort(); /* the round trip */
    return 0;
}

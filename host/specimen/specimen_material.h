/* specimen_material.h - a DEM material: a preset or a material file.
 *
 * `--specimen dem:NAME` takes a preset (fresh, dry, model1, ...) or, where
 * NAME is no preset, a material file: the DEM keys' values in CSV (libcsv),
 * as `tensile calibrate` writes them (docs/series.md):
 *
 *     key,value,unit
 *     dem_kn_n_per_m,2.9e+04,N/m
 *
 * The header names the columns: key and value are needed, unit is checked
 * against the key's where given, others are ignored. Every key is a DEM key
 * (`dem_...` of `tensile params`, not dem_threads), at most once, within its
 * range; a key the file leaves out keeps the default preset's value. A bad
 * file is refused whole with "FILE line N: what". */
#ifndef SPECIMEN_MATERIAL_H
#define SPECIMEN_MATERIAL_H

#include <stdbool.h>             /* bool */
#include <stddef.h>              /* size_t */
#include <stdio.h>               /* FILE */
#include "host/common/hparams.h" /* hparams_t */

/* True for a key a material file holds (the DEM's, not dem_threads). */
bool material_key(hparam_id_t id);

/* The material NAME (preset or file) into the DEM keys of p, except those
 * marked in user_set (NULL: none). 0, or -1 with a message. */
int material_apply(const char *name, hparams_t *p, const bool *user_set, char *err, size_t err_len);

/* A material file of the DEM keys of p, every one, with its unit; the first
 * comment line says what it is (note, one line). */
void material_write(FILE *fp, const hparams_t *p, const char *note);

#endif /* SPECIMEN_MATERIAL_H */

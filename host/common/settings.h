/* settings.h - every key of a run: the controller's table and the host's, as the
 * user set them (`--set KEY=VALUE`), checked before anything starts. */
#ifndef SETTINGS_H
#define SETTINGS_H

#include <stdbool.h>                /* bool */
#include <stddef.h>                 /* size_t */
#include <stdint.h>                 /* int32_t */
#include <stdio.h>                  /* FILE */
#include "dem_core/dumbbell.h"      /* dumbbell_t */
#include "firmware/params.h"        /* PARAM_COUNT, param_table */
#include "hparams.h"                /* hparams_t */

typedef struct {
    int32_t fw[PARAM_COUNT]; /* controller parameters, in their stored units */
    bool fw_set[PARAM_COUNT];
    hparams_t hp;
    bool hp_set[HPARAM_COUNT];
    /* The test method file the keys were loaded from (--method FILE,
     * host/common/method.h), "" for none, and which keys hold its values
     * (a --set of a key takes it over). */
    char method_file[1024];
    bool fw_from_method[PARAM_COUNT];
    bool hp_from_method[HPARAM_COUNT];
} settings_t;

void settings_defaults(settings_t *s);
/* "KEY=VALUE" in the key's user unit; 0, or -1 with a message. */
int settings_assign(settings_t *s, const char *assignment, char *err, size_t err_len);
/* Checks across keys (a possible specimen, limits in order); 0 or -1. */
int settings_check(const settings_t *s, char *err, size_t err_len);
/* The specimen's shape from the keys. */
dumbbell_t settings_geometry(const settings_t *s);
/* A controller value in its user unit (stored / scale). */
double settings_fw_user(const settings_t *s, param_id_t id);
/* The current value of key in its user unit, as text that reads back as
 * the same value ("5", "0.43", "3.5e+04"); 0, or -1 for an unknown key. */
int settings_value_text(const settings_t *s, const char *key, char *buf, size_t n);
/* `tensile params`: every key with unit, default, range and meaning. */
void settings_print_table(FILE *out);

#endif /* SETTINGS_H */

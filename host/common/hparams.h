/* hparams.h - host-side parameters (plant, specimen, DEM): the table and a store.
 *
 * Together with the controller's table (firmware/params.h) these are every key
 * of `tensile params` and `--set`. */
#ifndef HPARAMS_H
#define HPARAMS_H

typedef enum {
#define HPARAM(id, key, unit, min, max, def, help) HPARAM_##id,
#include "hparams.def"
#include "dem_params.def"
#undef HPARAM
    HPARAM_COUNT
} hparam_id_t;

typedef struct {
    const char *key;
    const char *unit;
    double min, max, def;
    const char *help;
} hparam_desc_t;

extern const hparam_desc_t hparam_table[HPARAM_COUNT];

typedef struct {
    double v[HPARAM_COUNT];
} hparams_t;

void hparams_defaults(hparams_t *p);
/* HPARAM_COUNT when not found. */
hparam_id_t hparam_find(const char *key);

#endif /* HPARAMS_H */

/* hparams.c - the host-side parameter table (see hparams.h). */
#include "hparams.h"
#include <string.h> /* strcmp */

const hparam_desc_t hparam_table[HPARAM_COUNT] = {
#define HPARAM(id, key_, unit_, min_, max_, def_, help_) { key_, unit_, min_, max_, def_, help_ },
#include "hparams.def"
#include "dem_params.def"
#undef HPARAM
};

void hparams_defaults(hparams_t *p)
{
    for (int i = 0; i < HPARAM_COUNT; i++)
        p->v[i] = hparam_table[i].def;
}

hparam_id_t hparam_find(const char *key)
{
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (strcmp(hparam_table[i].key, key) == 0)
            return (hparam_id_t)i;
    return HPARAM_COUNT;
}

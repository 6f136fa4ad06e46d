/* specimen_factory.c - a specimen model by name (see specimen_factory.h). */
#include "specimen_factory.h"
#include <stdio.h>              /* snprintf */
#include <string.h>             /* strcmp, strncmp */
#include "specimen_csv.h"       /* specimen_csv_create */
#include "specimen_dem.h"       /* specimen_dem_create, specimen_dem_preset_apply */
#include "specimen_elastic.h"   /* specimen_elastic_create */
#include "specimen_material.h"  /* material_apply: a preset or a material file */

const char specimen_default_name[] = "dem";

specimen_t *specimen_create(const char *name, const settings_t *s, uint64_t seed, char *err, size_t err_len)
{
    dumbbell_t g = settings_geometry(s);
    if (strcmp(name, "dem") == 0 || strncmp(name, "dem:", 4) == 0) {
        /* the preset (or material file) first, then every key the user set on top of it */
        const char *preset = name[3] == ':' ? name + 4 : "";
        hparams_t hp = s->hp;
        if (material_apply(preset, &hp, s->hp_set, err, err_len) != 0)
            return NULL;
        return specimen_dem_create("", &g, &hp, seed, err, err_len); /* the preset is in hp */
    }
    if (strcmp(name, "elastic") == 0)
        return specimen_elastic_create(&g, s->hp.v[HPARAM_SPECIMEN_MODULUS_MPA] * 1e6,
                                       s->hp.v[HPARAM_SPECIMEN_STRENGTH_MPA] * 1e6, err, err_len);
    if (strncmp(name, "csv:", 4) == 0)
        return specimen_csv_create(name + 4, err, err_len);
    snprintf(err, err_len, "unknown specimen '%s' (known: dem, dem:PRESET, dem:MATERIAL_FILE, elastic, csv:FILE)", name);
    return NULL;
}

/* specimen_material.c - DEM materials: presets and material files (see specimen_material.h). */
#include "specimen_material.h"
#include <math.h>                /* isfinite */
#include <stdlib.h>              /* strtod */
#include <string.h>              /* strcmp, strncmp */
#include "host/common/csvio.h"   /* csv_in_read, csv_out_* */
#include "specimen_dem.h"        /* specimen_dem_preset_apply */

#define MATERIAL_MAX_BYTES (64 * 1024)

bool material_key(hparam_id_t id)
{
    return id < HPARAM_COUNT && strncmp(hparam_table[id].key, "dem_", 4) == 0 && id != HPARAM_DEM_THREADS;
}

typedef struct {
    const char *path;
    int col_key, col_value, col_unit;
    bool header_seen;
    bool seen[HPARAM_COUNT];
    double v[HPARAM_COUNT];
} material_reader_t;

static int on_row(void *ctx, long line, char **f, int n, char *err, size_t err_len)
{
    material_reader_t *r = ctx;
    if (n == 1 && f[0][0] == '\0')
        return 0; /* a blank line */
    if (!r->header_seen) {
        r->header_seen = true;
        r->col_key = r->col_value = r->col_unit = -1;
        for (int i = 0; i < n; i++) {
            if (strcmp(f[i], "key") == 0)
                r->col_key = i;
            else if (strcmp(f[i], "value") == 0)
                r->col_value = i;
            else if (strcmp(f[i], "unit") == 0)
                r->col_unit = i;
        }
        if (r->col_key < 0 || r->col_value < 0) {
            snprintf(err, err_len, "%s line %ld: the header needs a 'key' and a 'value' column (key,value,unit)",
                     r->path, line);
            return -1;
        }
        return 0;
    }
    const int need = r->col_key > r->col_value ? r->col_key : r->col_value;
    if (n <= need) {
        snprintf(err, err_len, "%s line %ld: %d field%s, the header's key and value need %d", r->path, line, n,
                 n == 1 ? "" : "s", need + 1);
        return -1;
    }
    const char *key = f[r->col_key], *text = f[r->col_value];
    const hparam_id_t id = hparam_find(key);
    if (!material_key(id)) {
        snprintf(err, err_len, "%s line %ld: '%s' is not a DEM key of a material (dem_... of tensile params)",
                 r->path, line, key);
        return -1;
    }
    const hparam_desc_t *h = &hparam_table[id];
    if (r->seen[id]) {
        snprintf(err, err_len, "%s line %ld: %s is given twice", r->path, line, key);
        return -1;
    }
    char *end;
    const double v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(v)) {
        snprintf(err, err_len, "%s line %ld: %s: '%s' is not a number", r->path, line, key, text);
        return -1;
    }
    if (v < h->min || v > h->max) {
        snprintf(err, err_len, "%s line %ld: %s: %g %s is outside %g..%g", r->path, line, key, v, h->unit, h->min,
                 h->max);
        return -1;
    }
    if (r->col_unit >= 0 && r->col_unit < n && f[r->col_unit][0] != '\0' && strcmp(f[r->col_unit], h->unit) != 0) {
        snprintf(err, err_len, "%s line %ld: %s is in %s, not '%s'", r->path, line, key,
                 h->unit[0] ? h->unit : "no unit", f[r->col_unit]);
        return -1;
    }
    r->seen[id] = true;
    r->v[id] = v;
    return 0;
}

int material_apply(const char *name, hparams_t *p, const bool *user_set, char *err, size_t err_len)
{
    /* a preset by name first; only a name that is none is read as a file */
    char preset_err[256];
    if (specimen_dem_preset_apply(name, p, user_set, preset_err, sizeof preset_err) == 0)
        return 0;
    static material_reader_t r;
    memset(&r, 0, sizeof r);
    r.path = name;
    char file_err[512];
    if (csv_in_read(name, MATERIAL_MAX_BYTES, on_row, &r, file_err, sizeof file_err) != 0) {
        if (strchr(name, '/') == NULL && strchr(name, '.') == NULL) /* meant as a preset */
            snprintf(err, err_len, "%s (and no material file '%s')", preset_err, name);
        else
            snprintf(err, err_len, "material %s", file_err);
        return -1;
    }
    if (!r.header_seen) {
        snprintf(err, err_len, "material %s: empty (a header key,value,unit, then one row per DEM key)", name);
        return -1;
    }
    /* the default preset under the file, then the file, the user's keys kept */
    hparams_t out = *p;
    if (specimen_dem_preset_apply("", &out, user_set, err, err_len) != 0)
        return -1;
    for (int id = 0; id < HPARAM_COUNT; id++)
        if (r.seen[id] && (user_set == NULL || !user_set[id]))
            out.v[id] = r.v[id];
    *p = out;
    return 0;
}

void material_write(FILE *fp, const hparams_t *p, const char *note)
{
    fprintf(fp, "# %s\n", note);
    csv_out_t w;
    csv_out_init(&w, fp);
    csv_out_text(&w, "key");
    csv_out_text(&w, "value");
    csv_out_text(&w, "unit");
    csv_out_end_row(&w);
    for (int id = 0; id < HPARAM_COUNT; id++) {
        if (!material_key((hparam_id_t)id))
            continue;
        csv_out_text(&w, hparam_table[id].key);
        csv_out_num(&w, "%.17g", p->v[id]); /* every bit: a saved material reads back the same */
        csv_out_text(&w, hparam_table[id].unit);
        csv_out_end_row(&w);
    }
}

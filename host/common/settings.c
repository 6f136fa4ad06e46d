/* settings.c - parse, check and list every key of a run (see settings.h). */
#include "settings.h"
#include <errno.h>             /* errno */
#include <math.h>              /* round, isfinite */
#include <stdlib.h>            /* strtod */
#include <string.h>            /* strchr, strlen */
#include "firmware/analysis.h" /* analysis_window_check */
#include "od.h"                /* od_stored_unit */

void settings_defaults(settings_t *s)
{
    memset(s, 0, sizeof *s);
    for (int i = 0; i < PARAM_COUNT; i++)
        s->fw[i] = param_table[i].def;
    hparams_defaults(&s->hp);
}

static int parse_number(const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

/* Decimals that a stored unit resolves (scale 1000 -> 3). */
static int scale_decimals(int32_t scale)
{
    int d = 0;
    while (scale >= 10) {
        scale /= 10;
        d++;
    }
    return d;
}

/* A stored value in user units, without trailing zeros. */
static const char *fmt_user(char *buf, size_t n, int32_t stored, int32_t scale)
{
    snprintf(buf, n, "%.*f", scale_decimals(scale), (double)stored / scale);
    if (strchr(buf, '.')) {
        char *e = buf + strlen(buf) - 1;
        while (*e == '0')
            *e-- = '\0';
        if (*e == '.')
            *e = '\0';
    }
    return buf;
}

/* " " before a unit, nothing before none ("5 mm/min", "5"). */
static const char *unit_gap(const char *unit)
{
    return unit[0] ? " " : "";
}

int settings_assign(settings_t *s, const char *assignment, char *err, size_t err_len)
{
    const char *eq = strchr(assignment, '=');
    if (!eq || eq == assignment) {
        snprintf(err, err_len, "expected KEY=VALUE, got '%s'", assignment);
        return -1;
    }
    char key[128];
    size_t klen = (size_t)(eq - assignment);
    if (klen >= sizeof key) {
        snprintf(err, err_len, "key too long in '%s'", assignment);
        return -1;
    }
    memcpy(key, assignment, klen);
    key[klen] = '\0';
    const char *text = eq + 1;
    double v;
    param_id_t pid = param_find_key(key);
    hparam_id_t hid = hparam_find(key);
    if (pid == PARAM_COUNT && hid == HPARAM_COUNT) {
        snprintf(err, err_len, "unknown key '%s' (tensile params lists them)", key);
        return -1;
    }
    if (parse_number(text, &v) != 0) {
        snprintf(err, err_len, "%s: '%s' is not a number", key, text);
        return -1;
    }
    if (pid != PARAM_COUNT) {
        const param_desc_t *d = &param_table[pid];
        double stored = v * d->scale;
        /* The range holds the value as stored, after rounding: max + 0.5
         * passed a check of the unrounded value and was stored as max + 1. */
        double rounded = round(stored);
        if (rounded < d->min || rounded > d->max) {
            char lo[32], hi[32];
            snprintf(err, err_len, "%s: %s%s%s is outside %s..%s%s%s", key, text, unit_gap(d->unit), d->unit,
                     fmt_user(lo, sizeof lo, d->min, d->scale), fmt_user(hi, sizeof hi, d->max, d->scale),
                     unit_gap(d->unit), d->unit);
            return -1;
        }
        if (fabs(stored - rounded) > 1e-6 * fabs(stored) + 1e-9) {
            snprintf(err, err_len, "%s: %s has more decimals than the controller keeps (%d)", key, text,
                     scale_decimals(d->scale));
            return -1;
        }
        s->fw[pid] = (int32_t)rounded;
        s->fw_set[pid] = true;
        s->fw_from_method[pid] = false;
    } else {
        const hparam_desc_t *d = &hparam_table[hid];
        if (v < d->min || v > d->max) {
            snprintf(err, err_len, "%s: %s%s%s is outside %g..%g%s%s", key, text, unit_gap(d->unit), d->unit,
                     d->min, d->max, unit_gap(d->unit), d->unit);
            return -1;
        }
        s->hp.v[hid] = v;
        s->hp_set[hid] = true;
        s->hp_from_method[hid] = false;
    }
    return 0;
}

int settings_value_text(const settings_t *s, const char *key, char *buf, size_t n)
{
    param_id_t pid = param_find_key(key);
    if (pid != PARAM_COUNT) {
        fmt_user(buf, n, s->fw[pid], param_table[pid].scale);
        return 0;
    }
    hparam_id_t hid = hparam_find(key);
    if (hid == HPARAM_COUNT)
        return -1;
    /* the shortest of %.15g..%.17g that strtod reads back to the same double */
    double v = s->hp.v[hid];
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buf, n, "%.*g", digits, v);
        if (strtod(buf, NULL) == v)
            break;
    }
    return 0;
}

dumbbell_t settings_geometry(const settings_t *s)
{
    dumbbell_t g;
    g.length_m = s->hp.v[HPARAM_SPECIMEN_LENGTH_MM] * 1e-3;
    g.end_width_m = s->hp.v[HPARAM_END_WIDTH_MM] * 1e-3;
    g.neck_width_m = s->fw[PARAM_NECK_WIDTH_UM] * 1e-6;
    g.neck_length_m = s->hp.v[HPARAM_NECK_LENGTH_MM] * 1e-3;
    g.fillet_radius_m = s->hp.v[HPARAM_FILLET_RADIUS_MM] * 1e-3;
    g.thickness_m = s->fw[PARAM_THICKNESS_UM] * 1e-6;
    g.grip_distance_m = s->fw[PARAM_GAUGE_LENGTH_UM] * 1e-6;
    return g;
}

double settings_fw_user(const settings_t *s, param_id_t id)
{
    return (double)s->fw[id] / param_table[id].scale;
}

int settings_check(const settings_t *s, char *err, size_t err_len)
{
    dumbbell_t g = settings_geometry(s);
    if (dumbbell_check(&g, err, err_len) != 0)
        return -1;
    /* Limit switches inside the soft limits are allowed: that is how the
     * switches themselves are tested, and a machine may be set up so. */
    if (s->fw[PARAM_CAL_SPAN_COUNTS] == s->fw[PARAM_CAL_ZERO_COUNTS]) {
        snprintf(err, err_len, "adc_cal_span_counts must differ from adc_cal_zero_counts");
        return -1;
    }
    /* the controller refuses START with these too (SEQ_REFUSED_METHOD) */
    switch (analysis_window_check(s->fw[PARAM_MODULUS_STRAIN_LO_PPM], s->fw[PARAM_MODULUS_STRAIN_HI_PPM],
                                  s->fw[PARAM_MODULUS_FORCE_LO_MN], s->fw[PARAM_MODULUS_FORCE_HI_MN])) {
    case ANALYSIS_CFG_STRAIN_WINDOW:
        snprintf(err, err_len, "modulus_strain_lo_pct (%g %%) must be below modulus_strain_hi_pct (%g %%)",
                 settings_fw_user(s, PARAM_MODULUS_STRAIN_LO_PPM), settings_fw_user(s, PARAM_MODULUS_STRAIN_HI_PPM));
        return -1;
    case ANALYSIS_CFG_FORCE_WINDOW:
        snprintf(err, err_len, "modulus_force_lo_n (%g N) must be below modulus_force_hi_n (%g N)",
                 settings_fw_user(s, PARAM_MODULUS_FORCE_LO_MN), settings_fw_user(s, PARAM_MODULUS_FORCE_HI_MN));
        return -1;
    default:
        break;
    }
    return 0;
}

void settings_print_table(FILE *out)
{
    char a[32], b[32], c[32], idx[8];
    fprintf(out, "%-32s %-6s %-8s %12s %14s %14s %-8s  %s\n", "key", "index", "unit", "default", "min", "max",
            "stored", "meaning");
    fprintf(out, "# controller (firmware/params.def): sent over SDO to object INDEX, subindex 0, an INTEGER32\n"
                 "# in the STORED unit (docs/tensile.eds)\n");
    for (int i = 0; i < PARAM_COUNT; i++) {
        const param_desc_t *d = &param_table[i];
        snprintf(idx, sizeof idx, "0x%04X", (unsigned)d->od_index);
        fprintf(out, "%-32s %-6s %-8s %12s %14s %14s %-8s  %s\n", d->key, idx, d->unit,
                fmt_user(a, sizeof a, d->def, d->scale), fmt_user(b, sizeof b, d->min, d->scale),
                fmt_user(c, sizeof c, d->max, d->scale), od_stored_unit((param_id_t)i), d->help);
    }
    fprintf(out, "# machine and specimen (host/common/hparams.def, host/common/dem_params.def)\n");
    for (int i = 0; i < HPARAM_COUNT; i++) {
        const hparam_desc_t *d = &hparam_table[i];
        fprintf(out, "%-32s %-6s %-8s %12g %14g %14g %-8s  %s\n", d->key, "-", d->unit, d->def, d->min, d->max, "-",
                d->help);
    }
}

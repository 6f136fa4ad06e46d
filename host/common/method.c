/* method.c - test method files: load, save, echo (see method.h, docs/methods.md). */
#include "method.h"
#include <errno.h>  /* errno */
#include <string.h> /* strchr, strcspn, strerror */

/* The method's keys in the file's order; a section starts where it is named.
 * The machine's own keys (leadscrew, encoder, calibration, gains, limits,
 * the plant's physics, fault injection, the DEM) are not a method's: they
 * belong to the machine and the specimen model. A calibration key in a
 * method would also override the load cell's certificate (run_calibrate). */
static const struct {
    const char *section;
    const char *key;
} method_keys[] = {
    { "the pull", "speed_mm_per_min" },
    { NULL, "return_speed_mm_per_min" },
    { NULL, "preload_n" },
    { NULL, "tare_ms" },
    { NULL, "telemetry_period_ms" },
    { "the specimen", "neck_width_mm" },
    { NULL, "thickness_mm" },
    { NULL, "gauge_length_mm" },
    { NULL, "specimen_length_mm" },
    { NULL, "end_width_mm" },
    { NULL, "neck_length_mm" },
    { NULL, "fillet_radius_mm" },
    { "the load cell", "load_cell_capacity_n" },
    { NULL, "overload_pct" },
    { NULL, "verified_range_min_pct" },
    { "modulus, toe and yield (docs/analysis.md)", "modulus_method" },
    { NULL, "modulus_strain_lo_pct" },
    { NULL, "modulus_strain_hi_pct" },
    { NULL, "modulus_force_lo_n" },
    { NULL, "modulus_force_hi_n" },
    { NULL, "toe_compensation" },
    { NULL, "yield_dip_pct" },
    { NULL, "yield_offset_pct" },
    { "the break", "break_threshold_pct" },
    { NULL, "break_activation_n" },
    { NULL, "break_sharp_drop_pct" },
};
#define METHOD_KEY_COUNT (sizeof method_keys / sizeof method_keys[0])

size_t method_key_count(void)
{
    return METHOD_KEY_COUNT;
}

const char *method_key(size_t i)
{
    return i < METHOD_KEY_COUNT ? method_keys[i].key : NULL;
}

static bool is_method_key(const char *key)
{
    for (size_t i = 0; i < METHOD_KEY_COUNT; i++)
        if (strcmp(method_keys[i].key, key) == 0)
            return true;
    return false;
}

/* A key of either table. */
typedef struct {
    param_id_t pid; /* PARAM_COUNT: a host key */
    hparam_id_t hid;
} key_ref_t;

static bool key_ref(const char *key, key_ref_t *r)
{
    r->pid = param_find_key(key);
    r->hid = r->pid == PARAM_COUNT ? hparam_find(key) : HPARAM_COUNT;
    return r->pid != PARAM_COUNT || r->hid != HPARAM_COUNT;
}

/* set by --set, not by the method file */
static bool key_set_over(const settings_t *s, key_ref_t r)
{
    return r.pid != PARAM_COUNT ? s->fw_set[r.pid] && !s->fw_from_method[r.pid]
                                : s->hp_set[r.hid] && !s->hp_from_method[r.hid];
}

static void mark_from_method(settings_t *s, key_ref_t r)
{
    if (r.pid != PARAM_COUNT)
        s->fw_from_method[r.pid] = true;
    else
        s->hp_from_method[r.hid] = true;
}

static char *trim(char *text)
{
    while (*text == ' ' || *text == '\t')
        text++;
    char *end = text + strlen(text);
    while (end > text && (end[-1] == ' ' || end[-1] == '\t' || end[-1] == '\r' || end[-1] == '\n'))
        *--end = '\0';
    return text;
}

#define METHOD_LINE_MAX 4096
#define METHOD_FILE_MAX (1 << 20) /* a method is a few kB; this bounds a device or a wrong file */

/* One line, comment and blanks removed, into tmp; 0, or -1 with the error. */
static int load_line(settings_t *tmp, const settings_t *given, char *line, char *err, size_t err_len,
                     int first_line_of[], size_t line_no)
{
    line[strcspn(line, "#")] = '\0';
    char *text = trim(line);
    if (*text == '\0')
        return 0;
    char *eq = strchr(text, '=');
    if (!eq) {
        snprintf(err, err_len, "expected KEY = VALUE, got '%s'", text);
        return -1;
    }
    *eq = '\0';
    char *key = trim(text), *value = trim(eq + 1);
    key_ref_t r;
    if (*key == '\0') {
        snprintf(err, err_len, "no key before '='");
        return -1;
    }
    if (!key_ref(key, &r)) {
        snprintf(err, err_len, "unknown key '%s' (tensile params lists them)", key);
        return -1;
    }
    int slot = r.pid != PARAM_COUNT ? (int)r.pid : PARAM_COUNT + (int)r.hid;
    if (first_line_of[slot]) {
        snprintf(err, err_len, "%s is set again (first on line %d)", key, first_line_of[slot]);
        return -1;
    }
    first_line_of[slot] = (int)line_no;
    if (*value == '\0') {
        snprintf(err, err_len, "%s: no value after '='", key);
        return -1;
    }
    char assignment[METHOD_LINE_MAX + 2];
    snprintf(assignment, sizeof assignment, "%s=%s", key, value);
    /* The value is checked even where a --set keeps its own. */
    settings_t scratch = *tmp;
    if (settings_assign(&scratch, assignment, err, err_len) != 0)
        return -1;
    if (!key_set_over(given, r)) {
        *tmp = scratch;
        mark_from_method(tmp, r);
    }
    return 0;
}

int method_load(settings_t *s, const char *path, char *err, size_t err_len)
{
    if (s->method_file[0]) {
        snprintf(err, err_len, "%s: one method at a time (%s is loaded already)", path, s->method_file);
        return -1;
    }
    if (strlen(path) >= sizeof s->method_file) {
        snprintf(err, err_len, "method file name longer than %zu bytes", sizeof s->method_file - 1);
        return -1;
    }
    FILE *fp = fopen(path, "r");
    if (!fp) {
        snprintf(err, err_len, "%s: cannot read the method file: %s", path, strerror(errno));
        return -1;
    }
    static settings_t tmp; /* a settings_t is a few kB: not on the stack */
    tmp = *s;
    int first_line_of[PARAM_COUNT + HPARAM_COUNT] = { 0 };
    static char line[METHOD_LINE_MAX + 1];
    size_t line_no = 0, keys = 0, total = 0;
    char why[512];
    int rc = 0, ch = 0;
    errno = 0;
    /* One line at a time, bounded: a device or a file with no line feed
     * (/dev/zero) is refused, not read for ever. */
    while (rc == 0 && ch != EOF) {
        size_t len = 0;
        while ((ch = getc(fp)) != EOF && ch != '\n' && len <= METHOD_LINE_MAX && ch != '\0')
            line[len++] = (char)ch;
        if (ch == EOF && len == 0)
            break;
        line_no++;
        total += len + 1;
        line[len <= METHOD_LINE_MAX ? len : METHOD_LINE_MAX] = '\0';
        if (ch == '\0') {
            snprintf(err, err_len, "%s:%zu: a NUL byte: not a text file", path, line_no);
            rc = -1;
        } else if (len > METHOD_LINE_MAX) {
            snprintf(err, err_len, "%s:%zu: line longer than %d bytes", path, line_no, METHOD_LINE_MAX);
            rc = -1;
        } else if (total > METHOD_FILE_MAX) {
            snprintf(err, err_len, "%s:%zu: longer than %d bytes: not a method file", path, line_no, METHOD_FILE_MAX);
            rc = -1;
        } else if (load_line(&tmp, s, line, why, sizeof why, first_line_of, line_no) != 0) {
            snprintf(err, err_len, "%s:%zu: %s", path, line_no, why);
            rc = -1;
        }
    }
    if (rc == 0 && ferror(fp)) {
        snprintf(err, err_len, "%s: cannot read the method file: %s", path, strerror(errno ? errno : EIO));
        rc = -1;
    }
    fclose(fp);
    if (rc != 0)
        return -1;
    for (size_t i = 0; i < PARAM_COUNT + HPARAM_COUNT; i++)
        keys += first_line_of[i] != 0;
    if (keys == 0) {
        snprintf(err, err_len, "%s: no KEY = VALUE line: not a method file", path);
        return -1;
    }
    snprintf(tmp.method_file, sizeof tmp.method_file, "%s", path);
    *s = tmp;
    return 0;
}

/* "mm/min, 0.001..1000: crosshead speed of the pull" */
static void key_comment(key_ref_t r, char *buf, size_t n)
{
    if (r.pid != PARAM_COUNT) {
        const param_desc_t *d = &param_table[r.pid];
        snprintf(buf, n, "%s%s%g..%g, default %g: %s", d->unit, d->unit[0] ? ", " : "", (double)d->min / d->scale,
                 (double)d->max / d->scale, (double)d->def / d->scale, d->help);
    } else {
        const hparam_desc_t *d = &hparam_table[r.hid];
        snprintf(buf, n, "%s%s%g..%g, default %g: %s", d->unit, d->unit[0] ? ", " : "", d->min, d->max, d->def,
                 d->help);
    }
}

static void write_key(FILE *fp, const settings_t *s, const char *key)
{
    key_ref_t r;
    char value[64], comment[512], line[128];
    if (!key_ref(key, &r) || settings_value_text(s, key, value, sizeof value) != 0)
        return;
    key_comment(r, comment, sizeof comment);
    snprintf(line, sizeof line, "%s = %s", key, value);
    fprintf(fp, "%-42s # %s\n", line, comment);
}

/* The keys beyond the method's that the user set, in table order: f(key) each. */
static void for_other_set_keys(const settings_t *s, void (*f)(void *ctx, const char *key), void *ctx)
{
    for (int i = 0; i < PARAM_COUNT; i++)
        if (s->fw_set[i] && !is_method_key(param_table[i].key))
            f(ctx, param_table[i].key);
    for (int i = 0; i < HPARAM_COUNT; i++)
        if (s->hp_set[i] && !is_method_key(hparam_table[i].key))
            f(ctx, hparam_table[i].key);
}

typedef struct {
    FILE *fp;
    const settings_t *s;
    bool heading_done;
} write_ctx_t;

static void write_other_key(void *ctx, const char *key)
{
    write_ctx_t *w = ctx;
    if (!w->heading_done)
        fprintf(w->fp, "\n# beyond the method's keys: set for this test (--set, or the method loaded)\n");
    w->heading_done = true;
    write_key(w->fp, w->s, key);
}

void method_write(FILE *fp, const settings_t *s)
{
    fprintf(fp, "# tensile test method, written by `tensile method save` (docs/methods.md).\n"
                "# One KEY = VALUE a line, in the unit the key names; '#' starts a comment.\n"
                "# Every KEY is one of `tensile params`; a key left out keeps its default.\n"
                "# Use it: tensile run --method FILE (tensile console and tensile plant take it too).\n");
    for (size_t i = 0; i < METHOD_KEY_COUNT; i++) {
        if (method_keys[i].section)
            fprintf(fp, "\n# %s\n", method_keys[i].section);
        write_key(fp, s, method_keys[i].key);
    }
    write_ctx_t w = { .fp = fp, .s = s };
    for_other_set_keys(s, write_other_key, &w);
}

typedef struct {
    FILE *fp;
    const settings_t *s;
    const char *indent;
    size_t width, col;
} echo_ctx_t;

static void echo_key(void *ctx, const char *key)
{
    echo_ctx_t *e = ctx;
    key_ref_t r;
    char value[64], item[192];
    if (!key_ref(key, &r) || settings_value_text(e->s, key, value, sizeof value) != 0)
        return;
    int len = snprintf(item, sizeof item, "%s%s=%s", key_set_over(e->s, r) ? "*" : "", key, value);
    size_t need = (size_t)len + 2;
    if (e->col > strlen(e->indent) && e->col + need > e->width) {
        fprintf(e->fp, "\n%s", e->indent);
        e->col = strlen(e->indent);
    } else if (e->col > strlen(e->indent)) {
        fputs("  ", e->fp);
        e->col += 2;
    }
    fputs(item, e->fp);
    e->col += (size_t)len;
}

void method_write_echo(FILE *fp, const settings_t *s, const char *indent, size_t width)
{
    bool over = false;
    for (int i = 0; i < PARAM_COUNT; i++)
        over |= s->fw_set[i] && !s->fw_from_method[i];
    for (int i = 0; i < HPARAM_COUNT; i++)
        over |= s->hp_set[i] && !s->hp_from_method[i];
    if (s->method_file[0])
        fprintf(fp, "%s", s->method_file);
    else
        fprintf(fp, "none loaded: the defaults");
    fprintf(fp, "%s\n%s", over ? s->method_file[0] ? "; * set by --set over the file" : "; * set by --set" : "",
            indent);
    echo_ctx_t e = { .fp = fp, .s = s, .indent = indent, .width = width, .col = strlen(indent) };
    for (size_t i = 0; i < METHOD_KEY_COUNT; i++)
        echo_key(&e, method_keys[i].key);
    for_other_set_keys(s, echo_key, &e);
    fputc('\n', fp);
}

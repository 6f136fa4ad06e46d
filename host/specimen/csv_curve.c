/* csv_curve.c - a force-elongation curve from CSV, parsed by libcsv (see csv_curve.h). */
#include "csv_curve.h"
#include <csv.h>    /* csv_parse: RFC 4180 fields */
#include <errno.h>  /* errno */
#include <math.h>   /* isfinite */
#include <stdbool.h> /* bool */
#include <stdio.h>  /* fopen, getline */
#include <stdlib.h> /* strtod, realloc */
#include <ctype.h>  /* tolower, isalnum */
#include <string.h> /* strcmp */
#include <sys/stat.h> /* fstat */
#include "host/common/csvio.h" /* csv_in_parse: the bounded line loop */

#define MAX_COLUMNS 64

/* The header spellings understood, as the error lists them. */
#define SPELLINGS                                                                          \
    "force_n, force_kn, \"Force (N)\", \"Load [kN]\"... and elongation_mm, extension_m, " \
    "\"Extension (mm)\", \"Displacement [mm]\"... (units N, kN, mN; mm, m, um)"

typedef struct {
    const char *path;
    csv_curve_t *curve;
    size_t capacity;
    long line;        /* the file line being parsed */
    int column;       /* field index within the row */
    int row;          /* rows seen, header included */
    int col_elong, col_force;
    double elong_to_mm, force_to_n; /* the columns' units */
    char names[MAX_COLUMNS][32];
    int columns;
    double elong_mm, force;
    int have;         /* bit0 elongation, bit1 force seen in this row */
    char *err;
    size_t err_len;
    int failed;
} reader_t;

static void failf(reader_t *r, const char *what, const char *text)
{
    if (r->failed)
        return;
    r->failed = 1;
    snprintf(r->err, r->err_len, "%s line %ld, column %s: %s%s%s", r->path, r->line,
             r->column < r->columns ? r->names[r->column] : "?", text ? "'" : "", text ? text : "", what);
}

/* A column name as spreadsheets and rigs write it: a quantity and a unit, in
 * any case, joined by '_', ' ', or with the unit in () or []: force_n,
 * "Force (N)", "load [kN]", elongation_mm, "Extension (mm)", displacement_m.
 * Sets the factor to N or mm; 0 when the name is no force or elongation. */
enum { COL_OTHER, COL_FORCE, COL_ELONGATION };
static int column_kind(const char *name, double *to_unit)
{
    /* its words as written, and lowered: a third word makes it another name */
    char raw[2][24] = { "", "" }, words[2][24] = { "", "" };
    int nw = 0, len = 0;
    for (const char *p = name;; p++) {
        const int c = (unsigned char)*p;
        if (c != '\0' && (isalnum(c) || c == 0xB5 || c == 0xC2)) { /* µ in Latin-1 or UTF-8 */
            if (len == 0 && ++nw > 2)
                return COL_OTHER;
            if (len < 23) {
                raw[nw - 1][len] = (char)c;
                words[nw - 1][len] = (char)tolower(c);
                len++;
            }
            continue;
        }
        len = 0; /* the arrays were zeroed: every word ends in '\0' */
        if (c == '\0')
            break;
    }
    if (nw != 2)
        return COL_OTHER;
    const char *q = words[0], *u = words[1];
    if (strcmp(q, "force") == 0 || strcmp(q, "load") == 0) {
        /* mN, or mn in a name written all in lower case (force_mn); MN would be
         * meganewtons, 10^9 times as much: too easily a millinewton in capitals
         * (FORCE (MN)) to be taken either way, so it is refused. */
        const bool mega = raw[1][0] == 'M';
        *to_unit = strcmp(u, "n") == 0    ? 1.0
                   : strcmp(u, "kn") == 0 ? 1e3
                   : strcmp(u, "mn") == 0 && !mega ? 1e-3
                                                   : 0.0;
        return *to_unit > 0.0 ? COL_FORCE : COL_OTHER;
    }
    if (strcmp(q, "elongation") == 0 || strcmp(q, "extension") == 0 || strcmp(q, "displacement") == 0) {
        *to_unit = strcmp(u, "mm") == 0                                          ? 1.0
                   : strcmp(u, "m") == 0                                         ? 1e3
                   : strcmp(u, "um") == 0 || strcmp(u, "\xc2\xb5m") == 0 ||
                           strcmp(u, "\xb5m") == 0                                ? 1e-3
                                                                                 : 0.0;
        return *to_unit > 0.0 ? COL_ELONGATION : COL_OTHER;
    }
    return COL_OTHER;
}

static void on_field(void *data, size_t len, void *ctx)
{
    reader_t *r = ctx;
    const char *text = data ? data : "";
    if (r->failed)
        return;
    if (r->row == 0) {
        if (r->columns >= MAX_COLUMNS) {
            snprintf(r->err, r->err_len, "%s line %ld: more than %d columns", r->path, r->line, MAX_COLUMNS);
            r->failed = 1;
            return;
        }
        snprintf(r->names[r->columns], sizeof r->names[0], "%s", text);
        double to_unit = 0.0;
        const int kind = column_kind(text, &to_unit);
        if (kind == COL_ELONGATION && r->col_elong < 0) { /* the first of its kind counts */
            r->col_elong = r->columns;
            r->elong_to_mm = to_unit;
        }
        if (kind == COL_FORCE && r->col_force < 0) {
            r->col_force = r->columns;
            r->force_to_n = to_unit;
        }
        r->columns++;
        r->column++;
        return;
    }
    if (r->column == r->col_elong || r->column == r->col_force) {
        char *end;
        errno = 0;
        double v = strtod(text, &end);
        /* All of the field, a NUL inside it included, must be the number. */
        if (end == text || end != text + len) {
            failf(r, "' is not a number", text);
            return;
        }
        if (!isfinite(v)) { /* 1e400: ERANGE too; 1e-320 is a (subnormal) number */
            failf(r, "' is out of range", text);
            return;
        }
        if (r->column == r->col_elong) {
            r->elong_mm = v * r->elong_to_mm;
            r->have |= 1;
        } else {
            r->force = v * r->force_to_n;
            r->have |= 2;
        }
    }
    r->column++;
}

static void on_row(int terminator, void *ctx)
{
    reader_t *r = ctx;
    (void)terminator;
    if (r->failed)
        return;
    if (r->row++ == 0) {
        if (r->col_elong < 0 || r->col_force < 0) {
            snprintf(r->err, r->err_len, "%s line %ld: the header needs %s%s%s column with its unit; understood: %s",
                     r->path, r->line, r->col_elong < 0 ? "an elongation" : "",
                     r->col_elong < 0 && r->col_force < 0 ? " and " : "", r->col_force < 0 ? "a force" : "",
                     SPELLINGS);
            r->failed = 1;
        }
        r->column = 0;
        return;
    }
    if (r->have != 3) {
        r->column = r->column < r->columns ? r->column : 0;
        snprintf(r->err, r->err_len, "%s line %ld: missing %s", r->path, r->line,
                 r->have == 0   ? "its values"
                 : (r->have & 1) ? r->names[r->col_force]
                                 : r->names[r->col_elong]);
        r->failed = 1;
        return;
    }
    csv_curve_t *c = r->curve;
    if (c->count >= CSV_CURVE_MAX_ROWS) {
        snprintf(r->err, r->err_len, "%s line %ld: a curve is at most %d MB and %d rows", r->path, r->line,
                 CSV_CURVE_MAX_BYTES >> 20, CSV_CURVE_MAX_ROWS);
        r->failed = 1;
        return;
    }
    double u = r->elong_mm * 1e-3;
    /* Rising by 1 pm at least: a step of a subnormal width makes the slope
     * infinite, and the plant's force NaN. */
    if (c->count > 0 && !(u - c->elongation_m[c->count - 1] >= CSV_CURVE_MIN_STEP_M)) {
        r->column = r->col_elong;
        char msg[96];
        snprintf(msg, sizeof msg, "elongation %g mm does not rise by 1 pm at least (previous %g mm)",
                 r->elong_mm, c->elongation_m[c->count - 1] * 1e3);
        failf(r, msg, NULL);
        return;
    }
    if (c->count == r->capacity) {
        size_t cap = r->capacity ? 2 * r->capacity : 256;
        double *e = realloc(c->elongation_m, cap * sizeof *e);
        if (e)
            c->elongation_m = e;
        double *f = e ? realloc(c->force_n, cap * sizeof *f) : NULL;
        if (!e || !f) {
            snprintf(r->err, r->err_len, "%s: out of memory", r->path);
            r->failed = 1;
            return;
        }
        c->force_n = f;
        r->capacity = cap;
    }
    c->elongation_m[c->count] = u;
    c->force_n[c->count] = r->force;
    c->count++;
    r->have = 0;
    r->column = 0;
}

int csv_curve_load(csv_curve_t *curve, const char *path, char *err, size_t err_len)
{
    memset(curve, 0, sizeof *curve);
    FILE *fp = fopen(path, "r");
    struct stat st;
    if (!fp || fstat(fileno(fp), &st) != 0 || S_ISDIR(st.st_mode)) {
        snprintf(err, err_len, "%s: %s", path, !fp ? strerror(errno) : "is a directory, not a curve file");
        if (fp)
            fclose(fp);
        return -1;
    }
    const int rc = csv_curve_read(curve, path, fp, err, err_len);
    fclose(fp);
    return rc;
}

int csv_curve_read(csv_curve_t *curve, const char *path, FILE *fp, char *err, size_t err_len)
{
    memset(curve, 0, sizeof *curve);
    reader_t r = { .path = path, .curve = curve, .col_elong = -1, .col_force = -1, .err = err,
                   .err_len = err_len };
    /* Lines of a bounded length from a bounded file: a curve is at most a
     * few MB, and csv:/dev/zero must not grow until the machine runs out
     * (the rows' bound is on_row's). */
    (void)csv_in_parse(fp, path, CSV_CURVE_MAX_BYTES, on_field, on_row, &r, &r.line, &r.failed, err, err_len);
    if (!r.failed && r.row == 0) {
        snprintf(err, err_len, "%s: empty file (a header with elongation_mm and force_n, then rows)", path);
        r.failed = 1;
    }
    if (!r.failed && curve->count < 2) {
        snprintf(err, err_len, "%s: the curve needs at least two rows, found %zu", path, curve->count);
        r.failed = 1;
    }
    if (r.failed) {
        csv_curve_free(curve);
        return -1;
    }
    return 0;
}

void csv_curve_free(csv_curve_t *curve)
{
    free(curve->elongation_m);
    free(curve->force_n);
    memset(curve, 0, sizeof *curve);
}

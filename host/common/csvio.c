/* csvio.c - CSV rows out and in through libcsv (see csvio.h). */
#include "csvio.h"
#include <csv.h>    /* csv_fwrite: quoting and escaping of a field */
#include <errno.h>    /* errno */
#include <stdlib.h>   /* malloc, free */
#include <string.h>   /* strpbrk, strlen, memcpy, strerror */
#include <sys/stat.h> /* fstat */

void csv_out_init(csv_out_t *w, FILE *fp)
{
    w->fp = fp;
    w->fields_in_row = 0;
}

static void separator(csv_out_t *w)
{
    if (w->fields_in_row++ > 0)
        fputc(',', w->fp);
}

void csv_out_text(csv_out_t *w, const char *text)
{
    separator(w);
    size_t len = strlen(text);
    /* quoted also with a space at either end: many readers (gnuplot among
     * them) trim an unquoted field's spaces */
    if (strpbrk(text, ",\"\r\n") != NULL || (len > 0 && (text[0] == ' ' || text[len - 1] == ' ')))
        csv_fwrite(w->fp, text, len);
    else
        fputs(text, w->fp);
}

void csv_out_num(csv_out_t *w, const char *fmt, double value)
{
    separator(w);
    fprintf(w->fp, fmt, value);
}

void csv_out_empty(csv_out_t *w)
{
    separator(w);
}

void csv_out_end_row(csv_out_t *w)
{
    fputc('\n', w->fp);
    w->fields_in_row = 0;
}

/* The reader: fields of the row being parsed, copied out of libcsv's buffer. */
typedef struct {
    const char *path;
    csv_in_row_fn row;
    void *ctx;
    char *fields[CSV_IN_MAX_FIELDS];
    int n;
    long line;
    int failed;
    char *err;
    size_t err_len;
} csv_in_t;

static void in_field(void *data, size_t len, void *ctx)
{
    csv_in_t *r = ctx;
    if (r->failed)
        return;
    if (r->n == CSV_IN_MAX_FIELDS) {
        snprintf(r->err, r->err_len, "%s line %ld: more than %d fields", r->path, r->line, CSV_IN_MAX_FIELDS);
        r->failed = 1;
        return;
    }
    char *copy = malloc(len + 1);
    if (copy == NULL) {
        snprintf(r->err, r->err_len, "%s: out of memory", r->path);
        r->failed = 1;
        return;
    }
    memcpy(copy, data, len);
    copy[len] = '\0';
    r->fields[r->n++] = copy;
}

static void in_free_fields(csv_in_t *r)
{
    for (int i = 0; i < r->n; i++)
        free(r->fields[i]);
    r->n = 0;
}

static void in_row(int terminator, void *ctx)
{
    csv_in_t *r = ctx;
    (void)terminator;
    if (!r->failed && r->row(r->ctx, r->line, r->fields, r->n, r->err, r->err_len) != 0)
        r->failed = 1;
    in_free_fields(r);
}

int csv_in_read(const char *path, size_t max_bytes, csv_in_row_fn row, void *ctx, char *err, size_t err_len)
{
    FILE *fp = fopen(path, "r");
    struct stat st;
    if (fp == NULL || fstat(fileno(fp), &st) != 0 || S_ISDIR(st.st_mode)) {
        snprintf(err, err_len, "%s: %s", path, fp == NULL ? strerror(errno) : "is a directory");
        if (fp)
            fclose(fp);
        return -1;
    }
    csv_in_t r = { .path = path, .row = row, .ctx = ctx, .err = err, .err_len = err_len };
    (void)csv_in_parse(fp, path, max_bytes, in_field, in_row, &r, &r.line, &r.failed, err, err_len);
    in_free_fields(&r);
    fclose(fp);
    return r.failed ? -1 : 0;
}

int csv_in_parse(FILE *fp, const char *path, size_t max_bytes, void (*field)(void *, size_t, void *),
                 void (*row)(int, void *), void *ctx, long *line_no, int *failed, char *err, size_t err_len)
{
    struct csv_parser p;
    csv_init(&p, CSV_STRICT | CSV_APPEND_NULL | CSV_STRICT_FINI);
    static char line[CSV_IN_MAX_LINE + 1];
    size_t total = 0;
    for (int c = 0; !*failed && c != EOF;) {
        size_t n = 0;
        while ((c = getc(fp)) != EOF) {
            if (c == '\0' || n == CSV_IN_MAX_LINE) {
                snprintf(err, err_len, "%s line %ld: %s", path, *line_no + 1,
                         c == '\0' ? "a NUL byte (not a text file?)" : "longer than 4096 bytes");
                *failed = 1;
                break;
            }
            line[n++] = (char)c;
            if (c == '\n')
                break;
        }
        if (*failed || n == 0)
            break;
        total += n;
        (*line_no)++;
        if (total > max_bytes) {
            snprintf(err, err_len, "%s line %ld: the file is over %zu bytes", path, *line_no, max_bytes);
            *failed = 1;
            break;
        }
        if (line[0] == '#')
            continue;
        if (csv_parse(&p, line, n, field, row, ctx) != n && !*failed) {
            snprintf(err, err_len, "%s line %ld: %s", path, *line_no, csv_strerror(csv_error(&p)));
            *failed = 1;
        }
    }
    if (!*failed && ferror(fp)) {
        snprintf(err, err_len, "%s: %s", path, strerror(errno));
        *failed = 1;
    }
    if (!*failed && csv_fini(&p, field, row, ctx) != 0) {
        snprintf(err, err_len, "%s line %ld: %s", path, *line_no, csv_strerror(csv_error(&p)));
        *failed = 1;
    }
    csv_free(&p);
    return *failed ? -1 : 0;
}

/* csvio.h - CSV rows out and in through libcsv (RFC 4180 quoting), numbers unquoted. */
#ifndef CSVIO_H
#define CSVIO_H

#include <stddef.h> /* size_t */
#include <stdio.h>  /* FILE */

typedef struct {
    FILE *fp;
    int fields_in_row;
} csv_out_t;

void csv_out_init(csv_out_t *w, FILE *fp);
/* A text field: quoted by libcsv when it holds a comma, quote or line break,
 * or starts or ends with a space. */
void csv_out_text(csv_out_t *w, const char *text);
/* A number printed with a printf format for one double ("%.6f", "%.9g"). */
void csv_out_num(csv_out_t *w, const char *fmt, double value);
/* An empty field. */
void csv_out_empty(csv_out_t *w);
void csv_out_end_row(csv_out_t *w);

/* CSV rows in, through libcsv: a whole file, one row at a time, with the line
 * it ends on. Lines of at most CSV_IN_MAX_LINE bytes, files of at most
 * max_bytes, rows of at most CSV_IN_MAX_FIELDS fields; lines starting with
 * '#' are comments. row() returns 0 to go on, or -1 with its message (which
 * should name the file and line) in err: the read stops there. 0, or -1 with
 * "FILE line N: what" (or row's message) in err. */
#define CSV_IN_MAX_LINE 4096
#define CSV_IN_MAX_FIELDS 64
typedef int (*csv_in_row_fn)(void *ctx, long line, char **fields, int nfields, char *err, size_t err_len);
int csv_in_read(const char *path, size_t max_bytes, csv_in_row_fn row, void *ctx, char *err, size_t err_len);

/* The line loop under csv_in_read, for a reader with its own libcsv
 * callbacks (the CSV curve): from fp, lines of at most CSV_IN_MAX_LINE bytes
 * and no NUL, max_bytes in all, '#' lines skipped, each line parsed with
 * field() and row(), then csv_fini. *line counts the lines read, for the
 * callbacks' messages; *failed (which they may set, with their message in
 * err) stops the loop. Returns 0, or -1 with "PATH line N: what" in err. */
int csv_in_parse(FILE *fp, const char *path, size_t max_bytes, void (*field)(void *, size_t, void *),
                 void (*row)(int, void *), void *ctx, long *line, int *failed, char *err, size_t err_len);

#endif /* CSVIO_H */

/* csvio.h - CSV rows out through libcsv (RFC 4180 quoting), numbers unquoted. */
#ifndef CSVIO_H
#define CSVIO_H

#include <stdio.h> /* FILE */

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

#endif /* CSVIO_H */

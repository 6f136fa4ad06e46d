/* csvio.c - CSV rows out through libcsv (see csvio.h). */
#include "csvio.h"
#include <csv.h>    /* csv_fwrite: quoting and escaping of a field */
#include <string.h> /* strpbrk, strlen */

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

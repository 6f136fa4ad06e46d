/* csv_curve.h - a force-elongation curve read from a CSV file with libcsv.
 *
 * The file has a header row naming its columns; the two that count are an
 * elongation and a force, each with its unit, in any order among others and
 * spelt as spreadsheets and rigs write them: `elongation_mm`, `force_N`,
 * "Extension (mm)", "Load [kN]", `displacement_m` (force or load in N, kN or mN;
 * elongation, extension or displacement in mm, m or um). The first column of
 * each kind counts; values are converted to N and m.
 * Every further row holds numbers; lines starting with '#' are comments. The
 * elongation must rise from row to row (it may not stay or go back). Errors
 * name the file's line and column. */
#ifndef CSV_CURVE_H
#define CSV_CURVE_H

#include <stddef.h> /* size_t */
#include <stdio.h>  /* FILE */

/* Bounds of what is read: the file and its rows (a line: CSV_IN_MAX_LINE, csvio.h). */
#define CSV_CURVE_MAX_BYTES (64 << 20)
#define CSV_CURVE_MAX_ROWS 1000000
#define CSV_CURVE_MIN_STEP_M 1e-12 /* the elongation rises by this at least */

typedef struct {
    double *elongation_m; /* rising */
    double *force_n;
    size_t count;
} csv_curve_t;

/* 0, or -1 with a message such as "curve.csv line 7, column force_n: 'abc' is
 * not a number". The curve is freed with csv_curve_free() on success only. */
int csv_curve_load(csv_curve_t *curve, const char *path, char *err, size_t err_len);
/* The same from an open stream (the file's name for the messages): the
 * reader itself, for a curve in memory (fmemopen) and for the fuzzer. */
int csv_curve_read(csv_curve_t *curve, const char *path, FILE *fp, char *err, size_t err_len);
void csv_curve_free(csv_curve_t *curve);

#endif /* CSV_CURVE_H */

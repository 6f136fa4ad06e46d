/* fuzz_csv.c - the CSV curve reader (host/specimen/csv_curve.c) on any bytes.
 *
 * The bytes are the file (through fmemopen). It must return (no crash, no
 * unbounded growth), and a curve it accepts must be what the plant can
 * replay: two rows or more, every value finite, the elongation rising by
 * 1 pm at least from row to row. */
#define _GNU_SOURCE /* fmemopen */
#include <math.h>                    /* isfinite */
#include <stdint.h>                  /* uint8_t */
#include <stdio.h>                   /* fmemopen */
#include <stdlib.h>                  /* abort */
#include "host/specimen/csv_curve.h" /* csv_curve_read */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0)
        return 0; /* fmemopen wants a buffer */
    FILE *fp = fmemopen((void *)data, size, "r");
    if (fp == NULL)
        return 0;
    csv_curve_t c;
    char err[256];
    const int rc = csv_curve_read(&c, "fuzz.csv", fp, err, sizeof err);
    fclose(fp);
    if (rc != 0)
        return 0;
    if (c.count < 2)
        abort();
    for (size_t k = 0; k < c.count; k++) {
        if (!isfinite(c.elongation_m[k]) || !isfinite(c.force_n[k]))
            abort();
        if (k > 0 && !(c.elongation_m[k] - c.elongation_m[k - 1] >= CSV_CURVE_MIN_STEP_M))
            abort();
    }
    csv_curve_free(&c);
    return 0;
}

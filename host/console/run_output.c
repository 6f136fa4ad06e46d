/* run_output.c - the files a test leaves (see run_output.h). */
#include "run_output.h"
#include <errno.h>            /* errno, ENOMEM */
#include <stdlib.h>           /* realloc, free */
#include "results_out.h"      /* results_write_csv, results_write_report */
#include "proto/proto_text.h" /* proto_*_name */

static const char *const curve_header[] = {
    "time_s", "position_mm", "extension_mm", "force_n", "stress_mpa", "strain_pct", "state",
};

int run_output_open(run_output_t *o, const char *dir, const settings_t *s)
{
    *o = (run_output_t){ 0 };
    if (make_dirs(dir) != 0 || outfile_open(&o->curve, dir, "curve.csv") != 0 ||
        outfile_open(&o->results, dir, "results.csv") != 0 || outfile_open(&o->report, dir, "report.txt") != 0 ||
        outfile_open(&o->log, dir, "can.log") != 0) {
        int saved = errno;
        run_output_discard(o);
        errno = saved;
        return -1;
    }
    o->area_mm2 = settings_fw_user(s, PARAM_NECK_WIDTH_UM) * settings_fw_user(s, PARAM_THICKNESS_UM);
    o->gauge_mm = settings_fw_user(s, PARAM_GAUGE_LENGTH_UM);
    csv_out_init(&o->curve_csv, o->curve.fp);
    for (size_t i = 0; i < sizeof curve_header / sizeof curve_header[0]; i++)
        csv_out_text(&o->curve_csv, curve_header[i]);
    csv_out_end_row(&o->curve_csv);
    return 0;
}

int run_output_open_page(run_output_t *o, const char *dir)
{
    if (report_page_open(&o->page, dir) != 0)
        return -1;
    o->with_page = true;
    return 0;
}

void run_output_sample(void *ctx, const console_sample_t *sample)
{
    run_output_t *o = ctx;
    if (o->rows_lost)
        return;
    if (o->rows_n == o->rows_cap) {
        size_t cap = o->rows_cap ? 2 * o->rows_cap : 8192;
        console_sample_t *p = realloc(o->rows, cap * sizeof *p);
        if (!p) {
            o->rows_lost = true;
            return;
        }
        o->rows = p;
        o->rows_cap = cap;
    }
    o->rows[o->rows_n++] = *sample;
}

/* One curve row (run_output.h has the columns' definitions). */
static void write_row(run_output_t *o, const console_sample_t *sample, double zero_mm)
{
    csv_out_t *w = &o->curve_csv;
    /* decimals: ms, nm, mN, and what those resolve in stress and strain */
    csv_out_num(w, "%.3f", sample->time_s);
    csv_out_num(w, "%.6f", sample->position_mm);
    csv_out_num(w, "%.6f", sample->extension_mm);
    csv_out_num(w, "%.3f", sample->force_n);
    csv_out_num(w, "%.6f", sample->force_n / o->area_mm2);
    csv_out_num(w, "%.5f", 100.0 * (sample->extension_mm - zero_mm) / o->gauge_mm);
    csv_out_text(w, proto_state_name(sample->state));
    csv_out_end_row(w);
}

static void free_rows(run_output_t *o)
{
    free(o->rows);
    o->rows = NULL;
    o->rows_n = o->rows_cap = 0;
}

FILE *run_output_log(const run_output_t *o)
{
    return o->log.fp;
}

int run_output_finish(run_output_t *o, const console_t *c, const settings_t *s, const char *specimen,
                      unsigned long long seed, double machine_time_s, const char *notes)
{
    if (o->rows_lost) {
        run_output_discard(o);
        errno = ENOMEM;
        return -1;
    }
    double zero_mm = results_strain_zero_mm(c);
    for (size_t i = 0; i < o->rows_n; i++)
        write_row(o, &o->rows[i], zero_mm);
    results_write_csv(o->results.fp, c);
    if (o->with_page) {
        /* the page shows report.txt as it is: the report once, in memory */
        char *report = NULL;
        size_t report_len = 0;
        FILE *mem = open_memstream(&report, &report_len);
        if (!mem) {
            run_output_discard(o);
            errno = ENOMEM;
            return -1;
        }
        results_write_report(mem, c, s, specimen, seed, machine_time_s, notes);
        fclose(mem);
        fwrite(report, 1, report_len, o->report.fp);
        report_page_write(&o->page, c, s, o->rows, o->rows_n, report);
        free(report);
    } else {
        results_write_report(o->report.fp, c, s, specimen, seed, machine_time_s, notes);
    }
    free_rows(o);
    outfile_t *files[] = { &o->curve, &o->results, &o->report, &o->log };
    int rc = 0, saved = 0;
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        if (rc == 0 && outfile_commit(files[i]) != 0) {
            saved = errno;
            rc = -1;
        }
        outfile_discard(files[i]); /* after a failure: drop the rest */
    }
    if (o->with_page) {
        if (rc == 0 && report_page_commit(&o->page) != 0) {
            saved = errno;
            rc = -1;
        }
        report_page_discard(&o->page);
        o->with_page = false;
    }
    if (rc != 0)
        errno = saved;
    return rc;
}

void run_output_discard(run_output_t *o)
{
    free_rows(o);
    outfile_discard(&o->curve);
    outfile_discard(&o->results);
    outfile_discard(&o->report);
    outfile_discard(&o->log);
    if (o->with_page)
        report_page_discard(&o->page);
    o->with_page = false;
}

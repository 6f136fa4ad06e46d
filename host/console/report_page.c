/* report_page.c - report.pdf and plot.png through gnuplot (see report_page.h). */
#include "report_page.h"
#include <errno.h>            /* errno, EINTR */
#include <fcntl.h>            /* open */
#include <stdio.h>            /* rename, snprintf */
#include <string.h>           /* strchr, strlen */
#include <sys/wait.h>         /* waitpid */
#include <unistd.h>           /* fork, execlp, chdir */
#include "results_out.h"      /* result_value, results_strain_zero_mm */
#include "host/common/csvio.h" /* csv_out_* */
#include "proto/proto.h"      /* PROTO_RES_*, PROTO_STATE_* */
#include "proto/proto_text.h" /* proto_method_name */

/* report.txt's lines are wrapped to this many characters on the page (at
 * the font size report.gp chooses, 160 fill the A4 page's width). */
#define PAGE_TEXT_COLUMNS 160

/* The script: fixed text, every number and string it shows comes from the
 * data files. Exit status 3: no cairo terminal in this gnuplot. */
static const char report_script[] =
    "# report.gp - one test's report page (report.pdf) and charts (plot.png), written\n"
    "# by tensile (host/console/report_page.c): `gnuplot report.gp` in this directory\n"
    "# redraws them from curve.csv, plot_modulus.csv, plot_marks.csv, plot_report.csv.\n"
    "if (!exists(\"pdf_out\")) pdf_out = 'report.pdf'\n"
    "if (!exists(\"png_out\")) png_out = 'plot.png'\n"
    "if (strstrt(GPVAL_TERMINALS, 'pdfcairo') == 0 || strstrt(GPVAL_TERMINALS, 'pngcairo') == 0) exit status 3\n"
    "set datafile separator ','\n"
    "# the specimen's part of the curve: the preload, the pull and its fall at the break\n"
    "loaded(s, f) = s eq 'preload' || s eq 'pull' || (s eq 'broken' && f >= 0) ? f : 1/0\n"
    "is(name) = stringcolumn(1) eq name\n"
    "curve_style = \"with lines lw 1.5 lc rgb '#1f4e9c' title 'curve'\"\n"
    "window_style = \"with lines lw 4 lc rgb '#d62728' title 'modulus over its window'\"\n"
    "line_style = \"with lines lw 2 dt (8,6) lc rgb '#d62728' notitle\"\n"
    "mark_style = \"with points pt 7 ps 1.1 lc rgb '#2a9d3a' title 'yield, peak, break'\"\n"
    "# each mark's label where the curve leaves room: the yield left of it, the peak\n"
    "# above, the break right of it; the modulus at its window's upper end\n"
    "labels(x, y) = sprintf(\"'plot_marks.csv' using %s:(is('yield') ? $%s : 1/0):6 with labels right offset -1,0.9 noenhanced notitle,\"\\\n"
    "  .\" 'plot_marks.csv' using %s:(is('peak') ? $%s : 1/0):6 with labels center offset 0,1.2 noenhanced notitle,\"\\\n"
    "  .\" 'plot_marks.csv' using %s:(is('break') ? $%s : 1/0):6 with labels left offset 1,-0.6 noenhanced notitle\", x, y, x, y, x, y)\n"
    "force_labels = labels('2', '3')\n"
    "stress_labels = labels('4', '5')\n"
    "room = \"set autoscale fix; set offsets graph 0.03, graph 0.36, graph 0.16, graph 0.03\"\n"
    "force_chart = \"set title 'force - extension'; set xlabel 'extension (mm, from the end of the preload)';\"\\\n"
    "  .\" set ylabel 'force (N)'; set key top left; set grid; @room;\"\\\n"
    "  .\" plot 'curve.csv' using 3:(loaded(stringcolumn(7), $4)) @curve_style,\"\\\n"
    "  .\" 'plot_modulus.csv' using 2:(is('window') ? $3 : 1/0) @window_style,\"\\\n"
    "  .\" 'plot_modulus.csv' using 2:(is('line') ? $3 : 1/0) @line_style,\"\\\n"
    "  .\" 'plot_modulus.csv' using 2:(is('label') ? $3 : 1/0):6 with labels left offset 2,-1 noenhanced notitle,\"\\\n"
    "  .\" 'plot_marks.csv' using 2:3 @mark_style, @force_labels\"\n"
    "stress_chart = \"set title 'stress - strain'; set xlabel 'strain (%, from the results'' zero)';\"\\\n"
    "  .\" set ylabel 'stress (MPa)'; set key top left; set grid; @room;\"\\\n"
    "  .\" plot 'curve.csv' using 6:(loaded(stringcolumn(7), $5)) @curve_style,\"\\\n"
    "  .\" 'plot_modulus.csv' using 4:(is('window') ? $5 : 1/0) @window_style,\"\\\n"
    "  .\" 'plot_modulus.csv' using 4:(is('line') ? $5 : 1/0) @line_style,\"\\\n"
    "  .\" 'plot_marks.csv' using 4:5 @mark_style, @stress_labels\"\n"
    "\n"
    "set terminal pngcairo size 1500,620 font 'DejaVu Sans,10'\n"
    "set output png_out\n"
    "set multiplot layout 1,2\n"
    "@force_chart\n"
    "@stress_chart\n"
    "unset multiplot\n"
    "set output\n"
    "\n"
    "# A4, portrait: the two charts, then report.txt in a font that fits its lines\n"
    "set terminal pdfcairo size 8.27in,11.69in font 'DejaVu Sans,7'\n"
    "set output pdf_out\n"
    "stats 'plot_report.csv' using 1 nooutput\n"
    "lines = STATS_max\n"
    "text_top = 0.60\n"
    "# a short report keeps the pitch of a long one: at least 72 rows to the height\n"
    "rows = lines > 72 ? lines : 72\n"
    "pitch_pt = (text_top - 0.015) * 11.69 * 72 / (rows + 1)\n"
    "# cairo sets DejaVu Sans Mono at 0.45 of the size per character, 0.75 high:\n"
    "# the size the lines' pitch allows, at most what fits 160 characters\n"
    "font_pt = pitch_pt / (1.2 * 0.75) < 7.6 ? pitch_pt / (1.2 * 0.75) : 7.6\n"
    "set multiplot\n"
    "set label 1 'Tensile test report' at screen 0.5, screen 0.982 center font 'DejaVu Sans Bold,12'\n"
    "set lmargin at screen 0.07; set rmargin at screen 0.50; set tmargin at screen 0.95; set bmargin at screen 0.65\n"
    "@force_chart\n"
    "unset label 1\n"
    "set lmargin at screen 0.58; set rmargin at screen 0.97\n"
    "@stress_chart\n"
    "unset title; unset xlabel; unset ylabel; unset grid; unset border; unset tics; unset key\n"
    "set lmargin at screen 0.04; set rmargin at screen 0.98; set tmargin at screen text_top; set bmargin at screen 0.015\n"
    "set xrange [0:1]; set yrange [-(rows + 0.5):-0.5]\n"
    "plot 'plot_report.csv' using (0):(-$1):2 with labels left noenhanced font sprintf('DejaVu Sans Mono,%g', font_pt)\n"
    "unset multiplot\n"
    "set output\n";

/* The curve's stress where the pull first reaches strain_pct (before the
 * peak), between the two samples around it; false where it does not. */
static bool curve_stress_at(const console_sample_t *rows, size_t peak_at, double zero_mm, double gauge_mm,
                            double area_mm2, double strain_pct, double *stress_mpa)
{
    for (size_t i = 1; i <= peak_at; i++) {
        if (rows[i].state != PROTO_STATE_PULL || rows[i - 1].state != PROTO_STATE_PULL)
            continue;
        double e0 = 100.0 * (rows[i - 1].extension_mm - zero_mm) / gauge_mm;
        double e1 = 100.0 * (rows[i].extension_mm - zero_mm) / gauge_mm;
        if (e0 <= strain_pct && e1 >= strain_pct && e1 > e0) {
            double t = (strain_pct - e0) / (e1 - e0);
            *stress_mpa = (rows[i - 1].force_n + t * (rows[i].force_n - rows[i - 1].force_n)) / area_mm2;
            return true;
        }
    }
    return false;
}

bool report_page_modulus_line(const console_t *c, const settings_t *s, const console_sample_t *rows, size_t n,
                              report_point_t ends[4], char *label, size_t label_len)
{
    const proto_result_t *m = &c->results[PROTO_RES_MODULUS];
    if (!c->have_result[PROTO_RES_MODULUS] || !(m->quality & PROTO_QUALITY_VALID) || m->value <= 0)
        return false;
    const char *unit;
    int decimals;
    const double e_mpa = result_value(m, &unit, &decimals);
    const double area_mm2 = settings_fw_user(s, PARAM_NECK_WIDTH_UM) * settings_fw_user(s, PARAM_THICKNESS_UM);
    const double gauge_mm = settings_fw_user(s, PARAM_GAUGE_LENGTH_UM);
    const double zero_mm = results_strain_zero_mm(c);
    double lo_pct = settings_fw_user(s, PARAM_MODULUS_STRAIN_LO_PPM);
    double hi_pct = settings_fw_user(s, PARAM_MODULUS_STRAIN_HI_PPM);
    /* the line: stress = anchor_mpa + e_mpa * (strain - anchor_pct) / 100 */
    double anchor_pct = 0.0, anchor_mpa = 0.0;
    double sum_strain = 0.0, sum_stress = 0.0, peak_mpa = 0.0;
    size_t count = 0, peak_at = 0;
    for (size_t i = 0; i < n; i++)
        if (rows[i].state == PROTO_STATE_PULL && rows[i].force_n > rows[peak_at].force_n)
            peak_at = i;
    peak_mpa = rows && n ? rows[peak_at].force_n / area_mm2 : 0.0;
    const double f_lo = settings_fw_user(s, PARAM_MODULUS_FORCE_LO_MN), f_hi = settings_fw_user(s, PARAM_MODULUS_FORCE_HI_MN);
    double first_pct = 0.0, last_pct = 0.0;
    for (size_t i = 0; i < n && i <= peak_at; i++) {
        if (rows[i].state != PROTO_STATE_PULL)
            continue;
        double strain = 100.0 * (rows[i].extension_mm - zero_mm) / gauge_mm, stress = rows[i].force_n / area_mm2;
        bool in_window;
        if (m->method == PROTO_METHOD_FORCE_WINDOW)
            in_window = rows[i].force_n >= f_lo && rows[i].force_n <= f_hi;
        else
            in_window = strain >= lo_pct && strain <= hi_pct;
        if (!in_window)
            continue;
        if (count == 0)
            first_pct = strain;
        last_pct = strain;
        sum_strain += strain;
        sum_stress += stress;
        count++;
    }
    switch (m->method) {
    case PROTO_METHOD_CHORD:
    case PROTO_METHOD_REGRESSION:
    case PROTO_METHOD_FORCE_WINDOW:
        if (count == 0)
            return false;
        if (m->method == PROTO_METHOD_FORCE_WINDOW) {
            lo_pct = first_pct;
            hi_pct = last_pct;
        }
        /* A chord passes through the curve at its window's ends, a fit through
         * its points' centroid. Where the strains are toe-compensated, the
         * window's lower part is read on the toe replaced by a line (ASTM
         * D638), not on the raw curve that curve.csv holds: there the line
         * goes through the raw curve at the window's upper end. */
        if (m->method == PROTO_METHOD_CHORD || zero_mm != 0.0) {
            if (!curve_stress_at(rows, peak_at, zero_mm, gauge_mm, area_mm2, hi_pct, &anchor_mpa))
                return false;
            anchor_pct = hi_pct;
        } else {
            anchor_pct = sum_strain / (double)count;
            anchor_mpa = sum_stress / (double)count;
        }
        break;
    case PROTO_METHOD_AUTO_SEGMENT: {
        /* from where the straight run meets zero force, up to the peak's stress */
        const proto_result_t *toe = &c->results[PROTO_RES_TOE_OFFSET];
        if (!c->have_result[PROTO_RES_TOE_OFFSET] || !(toe->quality & PROTO_QUALITY_VALID) || !(e_mpa > 0.0))
            return false;
        int toe_decimals;
        anchor_pct = 100.0 * (result_value(toe, &unit, &toe_decimals) - zero_mm) / gauge_mm;
        anchor_mpa = 0.0;
        lo_pct = anchor_pct;
        hi_pct = anchor_pct + 100.0 * peak_mpa / e_mpa;
        break;
    }
    default:
        return false;
    }
    /* the window's ends, then the line from zero stress to the peak's */
    const double strains[4] = { lo_pct, hi_pct, anchor_pct - 100.0 * anchor_mpa / e_mpa,
                                anchor_pct + 100.0 * (peak_mpa - anchor_mpa) / e_mpa };
    for (int k = 0; k < 4; k++) {
        report_point_t *p = &ends[k];
        p->strain_pct = strains[k];
        p->stress_mpa = anchor_mpa + e_mpa * (strains[k] - anchor_pct) / 100.0;
        p->extension_mm = zero_mm + strains[k] / 100.0 * gauge_mm;
        p->force_n = p->stress_mpa * area_mm2;
    }
    snprintf(label, label_len, "E = %.*f MPa (%s)", decimals, e_mpa, proto_method_name(m->method));
    return true;
}

int report_page_open(report_page_t *p, const char *dir)
{
    *p = (report_page_t){ 0 };
    if (outfile_open(&p->script, dir, "report.gp") != 0 || outfile_open(&p->modulus, dir, "plot_modulus.csv") != 0 ||
        outfile_open(&p->marks, dir, "plot_marks.csv") != 0 || outfile_open(&p->text, dir, "plot_report.csv") != 0) {
        int saved = errno;
        report_page_discard(p);
        errno = saved;
        return -1;
    }
    return 0;
}

static void header(csv_out_t *w, const char *const *names, size_t n)
{
    for (size_t i = 0; i < n; i++)
        csv_out_text(w, names[i]);
    csv_out_end_row(w);
}

static void point_row(csv_out_t *w, const char *name, const report_point_t *p, const char *label)
{
    csv_out_text(w, name);
    csv_out_num(w, "%.6f", p->extension_mm);
    csv_out_num(w, "%.4f", p->force_n);
    csv_out_num(w, "%.5f", p->strain_pct);
    csv_out_num(w, "%.7f", p->stress_mpa);
    csv_out_text(w, label);
    csv_out_end_row(w);
}

/* A mark at a result pair (elongation from the zero, force), when both are valid. */
static void mark(csv_out_t *w, const console_t *c, const settings_t *s, const char *name, int elongation_index,
                 int force_index)
{
    const proto_result_t *e = &c->results[elongation_index], *f = &c->results[force_index];
    if (!c->have_result[elongation_index] || !c->have_result[force_index] || !(e->quality & PROTO_QUALITY_VALID) ||
        !(f->quality & PROTO_QUALITY_VALID))
        return;
    const char *unit;
    int decimals;
    report_point_t p;
    const double elongation_mm = result_value(e, &unit, &decimals);
    p.force_n = result_value(f, &unit, &decimals);
    p.extension_mm = results_strain_zero_mm(c) + elongation_mm;
    p.strain_pct = 100.0 * elongation_mm / settings_fw_user(s, PARAM_GAUGE_LENGTH_UM);
    p.stress_mpa = p.force_n / (settings_fw_user(s, PARAM_NECK_WIDTH_UM) * settings_fw_user(s, PARAM_THICKNESS_UM));
    char label[96];
    snprintf(label, sizeof label, "%s %.*f N at %.3f mm", name, decimals, p.force_n, elongation_mm);
    point_row(w, name, &p, label);
}

/* report.txt's lines (its title and underline left to the page's own), each
 * cut at PAGE_TEXT_COLUMNS where a space allows, the rest indented under
 * the line's text. */
static void write_text(csv_out_t *w, const char *text)
{
    int line_no = 0, skipped = 0;
    char buf[PAGE_TEXT_COLUMNS + 1];
    while (*text) {
        size_t len = strcspn(text, "\n");
        const char *next = text + len + (text[len] == '\n');
        /* "Tensile test report", "=====" and the blank line after them: the page has its own title */
        if (line_no == 0 && skipped < 3) {
            skipped++;
            text = next;
            continue;
        }
        /* a continuation goes under the line's last column (the text after its
         * last run of two spaces: a result's note), else under the text after
         * its first word (a heading's) */
        size_t indent = 0;
        for (size_t k = 2; k < len && k < PAGE_TEXT_COLUMNS; k++)
            if (text[k - 2] == ' ' && text[k - 1] == ' ' && text[k] != ' ')
                indent = k;
        if (indent == 0 || indent > 100) {
            indent = 0;
            while (indent < len && text[indent] != ' ')
                indent++;
            while (indent < len && text[indent] == ' ')
                indent++;
        }
        if (indent > 100 || indent >= len)
            indent = 4;
        bool first = true;
        const char *p = text;
        size_t left = len;
        do {
            size_t pad = first ? 0 : indent, room = PAGE_TEXT_COLUMNS - pad, take = left;
            if (take > room) {
                take = room;
                while (take > room / 2 && p[take] != ' ')
                    take--;
                if (take <= room / 2)
                    take = room;
            }
            snprintf(buf, sizeof buf, "%*s%.*s", (int)pad, "", (int)take, p);
            csv_out_num(w, "%.0f", (double)++line_no);
            csv_out_text(w, buf);
            csv_out_end_row(w);
            p += take;
            left -= take;
            while (left && *p == ' ') {
                p++;
                left--;
            }
            first = false;
        } while (left);
        text = next; /* a blank line is one empty row: it keeps its place */
    }
}

void report_page_write(report_page_t *p, const console_t *c, const settings_t *s, const console_sample_t *rows,
                       size_t n, const char *report_text)
{
    static const char *const line_header[] = { "part", "extension_mm", "force_n", "strain_pct", "stress_mpa", "label" };
    static const char *const mark_header[] = { "name", "extension_mm", "force_n", "strain_pct", "stress_mpa", "label" };
    static const char *const text_header[] = { "line", "text" };
    csv_out_t w;
    fputs(report_script, p->script.fp);

    csv_out_init(&w, p->modulus.fp);
    header(&w, line_header, 6);
    report_point_t ends[4];
    char label[96];
    if (report_page_modulus_line(c, s, rows, n, ends, label, sizeof label)) {
        /* the auto segment's window is not among the results: its line only */
        bool window = c->results[PROTO_RES_MODULUS].method != PROTO_METHOD_AUTO_SEGMENT;
        if (window) {
            point_row(&w, "window", &ends[0], "");
            point_row(&w, "window", &ends[1], "");
        }
        point_row(&w, "line", &ends[2], "");
        point_row(&w, "line", &ends[3], "");
        /* the value, by the middle of the window (of the line for the auto segment) */
        const report_point_t *a = window ? &ends[0] : &ends[2], *b = window ? &ends[1] : &ends[3];
        report_point_t mid = { (a->extension_mm + b->extension_mm) / 2, (a->force_n + b->force_n) / 2,
                               (a->strain_pct + b->strain_pct) / 2, (a->stress_mpa + b->stress_mpa) / 2 };
        point_row(&w, "label", &mid, label);
    }

    csv_out_init(&w, p->marks.fp);
    header(&w, mark_header, 6);
    mark(&w, c, s, "yield", PROTO_RES_ELONGATION_AT_YIELD, PROTO_RES_FORCE_AT_YIELD);
    mark(&w, c, s, "peak", PROTO_RES_ELONGATION_AT_PEAK, PROTO_RES_PEAK_FORCE);
    mark(&w, c, s, "break", PROTO_RES_ELONGATION_AT_BREAK, PROTO_RES_FORCE_AT_BREAK);

    csv_out_init(&w, p->text.fp);
    header(&w, text_header, 2);
    write_text(&w, report_text);
}

int report_page_commit(report_page_t *p)
{
    outfile_t *files[] = { &p->script, &p->modulus, &p->marks, &p->text };
    int rc = 0, saved = 0;
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        if (rc == 0 && outfile_commit(files[i]) != 0) {
            saved = errno;
            rc = -1;
        }
        outfile_discard(files[i]);
    }
    if (rc != 0)
        errno = saved;
    return rc;
}

void report_page_discard(report_page_t *p)
{
    outfile_discard(&p->script);
    outfile_discard(&p->modulus);
    outfile_discard(&p->marks);
    outfile_discard(&p->text);
}

report_page_render_t report_page_render(const char *dir)
{
    fflush(NULL);
    const pid_t pid = fork();
    if (pid == 0) {
        const int null_fd = open("/dev/null", O_WRONLY);
        if (null_fd >= 0) {
            dup2(null_fd, STDOUT_FILENO);
            dup2(null_fd, STDERR_FILENO);
        }
        if (chdir(dir) != 0)
            _exit(126);
        /* the part files' names: constants, no user data on gnuplot's command line */
        execlp("gnuplot", "gnuplot", "-e", "pdf_out = '.report.pdf.part'; png_out = '.plot.png.part'", "report.gp",
               (char *)NULL);
        _exit(127); /* not installed */
    }
    int status = 0;
    pid_t done = pid;
    if (pid > 0)
        while ((done = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
        } /* a stop signal has its handler, not SA_RESTART */
    char pdf_part[4200], png_part[4200], pdf[4200], png[4200];
    snprintf(pdf_part, sizeof pdf_part, "%s/.report.pdf.part", dir);
    snprintf(png_part, sizeof png_part, "%s/.plot.png.part", dir);
    snprintf(pdf, sizeof pdf, "%s/report.pdf", dir);
    snprintf(png, sizeof png, "%s/plot.png", dir);
    report_page_render_t r = REPORT_PAGE_FAILED;
    if (pid < 0 || done != pid || !WIFEXITED(status))
        r = REPORT_PAGE_FAILED;
    else if (WEXITSTATUS(status) == 127)
        r = REPORT_PAGE_NO_GNUPLOT;
    else if (WEXITSTATUS(status) == 3)
        r = REPORT_PAGE_NO_CAIRO;
    else if (WEXITSTATUS(status) == 0 && rename(pdf_part, pdf) == 0 && rename(png_part, png) == 0)
        r = REPORT_PAGE_RENDERED;
    if (r != REPORT_PAGE_RENDERED) {
        remove(pdf_part);
        remove(png_part);
    }
    return r;
}

const char *report_page_render_text(report_page_render_t r)
{
    switch (r) {
    case REPORT_PAGE_RENDERED:
        return "report.pdf and plot.png written";
    case REPORT_PAGE_NO_GNUPLOT:
        return "gnuplot not installed: no report.pdf, no plot.png (apt-get install gnuplot-nox; "
               "`gnuplot report.gp` in the directory draws them later)";
    case REPORT_PAGE_NO_CAIRO:
        return "this gnuplot has no cairo terminal (pdfcairo, pngcairo): no report.pdf, no plot.png "
               "(Debian's gnuplot-nox, gnuplot-qt or gnuplot-x11 have them)";
    default:
        return "gnuplot failed: no report.pdf, no plot.png";
    }
}

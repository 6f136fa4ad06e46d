/* cli_progress.c - the refreshing progress line (see cli_progress.h). */
#include "cli_progress.h"
#include <stdio.h>     /* fprintf */
#include <string.h>    /* memset */
#include <sys/ioctl.h> /* TIOCGWINSZ */
#include <time.h>      /* clock_gettime */
#include <unistd.h>    /* isatty */
#include "proto/proto.h" /* PROTO_STATE_* */

#define PROGRESS_PERIOD_S 0.1

static double wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void cli_progress_start(cli_progress_t *p, bool quiet)
{
    memset(p, 0, sizeof *p);
    p->enabled = !quiet && isatty(STDOUT_FILENO) && isatty(STDERR_FILENO);
    p->wall0_s = wall_s();
    p->next_draw_s = p->wall0_s;
}

bool cli_progress_due(cli_progress_t *p)
{
    if (!p->enabled)
        return false;
    double now = wall_s();
    if (now < p->next_draw_s)
        return false;
    p->next_draw_s = now + PROGRESS_PERIOD_S;
    return true;
}

/* "1 min 05 s", "42 s" */
static void format_duration(char *buf, size_t n, double s)
{
    if (s >= 60.0)
        snprintf(buf, n, "%d min %02d s", (int)(s / 60.0), (int)s % 60);
    else
        snprintf(buf, n, "%.0f s", s);
}

void cli_progress_draw(cli_progress_t *p, const cli_progress_values_t *v)
{
    if (!p->enabled)
        return;
    char line[256], bonds[48] = "", left[64] = "";
    if (v->bonds_broken >= 0)
        snprintf(bonds, sizeof bonds, "  bonds broken %ld", v->bonds_broken);
    double spent_s = wall_s() - p->wall0_s;
    /* wall time left: the machine time left at the speed the run has kept */
    if (v->machine_left_s >= 0.0 && v->machine_s > 0.0 && spent_s > 0.0) {
        char d[32];
        format_duration(d, sizeof d, v->machine_left_s * spent_s / v->machine_s);
        snprintf(left, sizeof left, "  wall time left ~%s", d);
    } else {
        snprintf(left, sizeof left, "  wall time left ?");
    }
    int len = snprintf(line, sizeof line, "%8.3f s %-8s force %9.3f N  strain %7.4f %%%s%s", v->machine_s, v->state,
                       v->force_n, v->strain_pct, bonds, left);
    /* A line longer than the terminal would wrap, and \r would redraw only
     * its last row: cut it to the width. */
    struct winsize ws;
    if (ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 1 && len >= (int)ws.ws_col)
        line[ws.ws_col - 1] = '\0';
    fprintf(stderr, "\r%s\033[K", line);
    fflush(stderr);
    p->drawn = true;
}

void cli_progress_end(cli_progress_t *p)
{
    if (p->enabled && p->drawn) {
        fprintf(stderr, "\r\033[K");
        fflush(stderr);
    }
    p->drawn = false;
}

double cli_progress_machine_left_s(const settings_t *s, uint8_t state, double extension_mm, double position_mm,
                                   bool nominal_break_known)
{
    const double speed_mm_s = settings_fw_user(s, PARAM_SPEED_UM_PER_MIN) / 60.0;
    const double return_mm_s = settings_fw_user(s, PARAM_RETURN_SPEED_UM_PER_MIN) / 60.0;
    switch (state) {
    case PROTO_STATE_INIT:
    case PROTO_STATE_IDLE:
    case PROTO_STATE_TARE:
    case PROTO_STATE_PRELOAD:
    case PROTO_STATE_PULL: {
        if (!nominal_break_known || !(s->hp.v[HPARAM_SPECIMEN_MODULUS_MPA] > 0.0))
            return -1.0;
        double break_mm = settings_fw_user(s, PARAM_GAUGE_LENGTH_UM) * s->hp.v[HPARAM_SPECIMEN_STRENGTH_MPA] /
                          s->hp.v[HPARAM_SPECIMEN_MODULUS_MPA];
        double to_go_mm = break_mm - extension_mm;
        if (to_go_mm < 0.0)
            return -1.0;
        /* the crosshead comes back from about where it broke */
        double back_mm = position_mm + to_go_mm;
        return to_go_mm / speed_mm_s + (back_mm > 0.0 ? back_mm : 0.0) / return_mm_s;
    }
    case PROTO_STATE_BROKEN:
    case PROTO_STATE_RETURN:
        return (position_mm > 0.0 ? position_mm : 0.0) / return_mm_s;
    default:
        return -1.0;
    }
}

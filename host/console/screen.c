/* screen.c - the interactive console's terminal (see screen.h). */
#include "screen.h"
#include <stdarg.h>           /* va_list */
#include <string.h>           /* memset, strlen */
#include <termios.h>          /* tcgetattr, tcsetattr */
#include <unistd.h>           /* isatty */
#include "proto/proto_text.h" /* proto_state_name, proto_emcy_name */

/* ---- the picture ---------------------------------------------------------------- */
typedef struct {
    char *out;
    size_t n, len;
    int lines;
} text_t;

static void put(text_t *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(text_t *t, const char *fmt, ...)
{
    if (t->len + 1 >= t->n)
        return;
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(t->out + t->len, t->n - t->len, fmt, ap);
    va_end(ap);
    if (w > 0)
        t->len = t->len + (size_t)w < t->n ? t->len + (size_t)w : t->n - 1;
    for (const char *p = fmt; *p; p++) /* every line of the picture ends with one '\n' in its format */
        t->lines += *p == '\n';
}

static void flag_words(uint8_t flags, char *buf, size_t n)
{
    static const struct {
        uint8_t bit;
        const char *word;
    } words[] = {
        { PROTO_FLAG_TARED, "tared" },   { PROTO_FLAG_ARMED, "armed" }, { PROTO_FLAG_BROKEN, "broken" },
        { PROTO_FLAG_RESULTS, "results" }, { PROTO_FLAG_DRIVE_ON, "drive" }, { PROTO_FLAG_ESTOP, "ESTOP" },
        { PROTO_FLAG_LIMIT, "LIMIT" },   { PROTO_FLAG_PEER_OK, "plant-ok" },
    };
    size_t len = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if ((flags & words[i].bit) && len + strlen(words[i].word) + 2 < n)
            len += (size_t)snprintf(buf + len, n - len, "%s%s", len ? " " : "", words[i].word);
}

/* The force-extension chart of the (last) test: '*' where a point falls,
 * the axes scaled to the largest values seen (at least 0.01 mm and 0.1 N). */
static void chart(text_t *t, const op_t *op)
{
    char grid[SCREEN_CHART_ROWS][SCREEN_CHART_COLS + 1];
    memset(grid, ' ', sizeof grid);
    double max_x = 0.01, max_y = 0.1;
    for (uint32_t i = 0; i < op->chart_n; i++) {
        if (op->chart[i].extension_mm > max_x)
            max_x = op->chart[i].extension_mm;
        if (op->chart[i].force_n > max_y)
            max_y = op->chart[i].force_n;
    }
    for (uint32_t i = 0; i < op->chart_n; i++) {
        double x = op->chart[i].extension_mm / max_x, y = op->chart[i].force_n / max_y;
        int col = x <= 0 ? 0 : (int)(x * (SCREEN_CHART_COLS - 1) + 0.5);
        int row = y <= 0 ? 0 : (int)(y * (SCREEN_CHART_ROWS - 1) + 0.5);
        grid[SCREEN_CHART_ROWS - 1 - row][col] = '*';
    }
    char rule[SCREEN_CHART_COLS + 1];
    memset(rule, '-', SCREEN_CHART_COLS);
    rule[SCREEN_CHART_COLS] = '\0';
    put(t, "%10.3f N +%s+\n", max_y, rule);
    for (int r = 0; r < SCREEN_CHART_ROWS; r++) {
        grid[r][SCREEN_CHART_COLS] = '\0';
        put(t, "%12s|%s|\n", r == SCREEN_CHART_ROWS / 2 ? "force " : "", grid[r]);
    }
    put(t, "%10.3f N +%s+\n", 0.0, rule);
    put(t, "%12s0 mm%*s%.4f mm\n", "", SCREEN_CHART_COLS - 24, "extension  ", max_x);
}

int screen_render(const op_t *op, const screen_view_t *view, char *out, size_t n)
{
    text_t t = { out, n, 0, 0 };
    if (n > 0)
        out[0] = '\0';
    char flags[96];
    flag_words(op->status.flags, flags, sizeof flags);
    if (op->have_status)
        put(&t, "tensile console  node 3 on %s   state %-7s [%s]\n", view->bus, proto_state_name(op->status.state),
            flags);
    else
        put(&t, "tensile console  node 3 on %s   state ?  (no STATUS from the controller yet)\n", view->bus);
    if (op->recording)
        put(&t, "test %u: recording into %s   t %.3f s\n", op->tests, view->out_dir,
            op->have_sample ? op->sample.time_s : 0.0);
    else if (op->tests > 0)
        put(&t, "test %u: over (t %.3f s)   next test into %s\n", op->tests, op->have_sample ? op->sample.time_s : 0.0,
            view->out_dir);
    else
        put(&t, "no test yet: the next goes into %s\n", view->out_dir);
    /* In a test the row is the curve's last sample (the same numbers as
     * curve.csv's row of that time), else the last telemetry pair. */
    bool from_test = op->recording && op->have_sample;
    double force = from_test ? op->sample.force_n : op->force_n;
    double position = from_test ? op->sample.position_mm : op->position_mm;
    double extension = from_test ? op->sample.extension_mm : op->extension_mm;
    if (op->have_live) {
        put(&t, "force     %12.3f N     peak      %12.3f N\n", force, op->peak_n);
        put(&t, "position  %12.6f mm    extension %12.6f mm\n", position, extension);
        put(&t, "stress    %12.4f MPa   strain    %12.4f %%\n", op_stress_mpa(op, force),
            op_strain_pct(op, extension));
    } else {
        put(&t, "force     %12s N     peak      %12.3f N\n", "-", op->peak_n);
        put(&t, "position  %12s mm    extension %12s mm\n", "-", "-");
        put(&t, "stress    %12s MPa   strain    %12s %%\n", "-", "-");
    }
    put(&t, "bus       frames %u  telemetry lost %u  EMCY %u (refusals %u)  malformed %u\n", op->frames,
        op->telemetry_lost, op->emcys, op->refusals, op->malformed);
    uint16_t fault = op->have_status && op->status.fault_code ? op->status.fault_code : op->fault_code;
    if (fault)
        put(&t, "fault     %s (EMCY 0x%04X)%s\n", proto_emcy_name(fault), fault,
            op->status.state == PROTO_STATE_FAULT ? ": clear it once its cause is gone" : "");
    else
        put(&t, "fault     none\n");
    put(&t, "method    %s   speed %g mm/min   jog speed %g mm/min\n",
        op->settings.method_file[0] ? op->settings.method_file : "(defaults and --set)",
        settings_fw_user(&op->settings, PARAM_SPEED_UM_PER_MIN), op->jog_speed_mm_per_min);
    if (op->show_help) {
        put(&t, "commands (a line, then Enter):\n");
        for (const char *p = op_help_text; *p;) {
            size_t len = strcspn(p, "\n");
            put(&t, "  %.*s\n", (int)len, p);
            p += len + (p[len] == '\n');
        }
    } else {
        chart(&t, op);
    }
    /* the newest four log lines, each on two rows at most (a method file's
     * error with its path is long) */
    int width = (view->cols > 20 ? view->cols : 80) - 1;
    for (int i = OP_LOG_LINES - 3; i >= 0; i--) {
        const char *line = op_log_line(op, (uint32_t)i);
        put(&t, "%.*s\n", width, line);
        if ((int)strlen(line) > width)
            put(&t, "  %.*s\n", width - 2, line + width);
    }
    int prompt = t.lines;
    put(&t, "> %s\n", view->input);
    put(&t, "Up/Down jog  Space stop (empty line)  Enter: a command  help  quit  Ctrl-C: stop and quit\n");
    return prompt;
}

void screen_draw(FILE *tty, const char *text, int prompt_line, size_t input_len)
{
    fputs("\x1b[H", tty); /* home */
    for (const char *p = text; *p; p++) {
        if (*p == '\n')
            fputs("\x1b[K\r\n", tty); /* clear the rest of the line: the last picture's tail */
        else
            fputc(*p, tty);
    }
    fputs("\x1b[J", tty); /* and below */
    fprintf(tty, "\x1b[%d;%zuH", prompt_line + 1, input_len + 3);
    fflush(tty);
}

/* ---- the terminal --------------------------------------------------------------- */
static struct termios saved;
static bool saved_ok;

bool screen_enter(int fd, FILE *tty)
{
    if (!isatty(fd) || tcgetattr(fd, &saved) != 0)
        return false;
    saved_ok = true;
    struct termios raw = saved;
    raw.c_lflag &= (tcflag_t) ~(ICANON | ECHO); /* ISIG kept: Ctrl-C is the stop signal */
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    if (tcsetattr(fd, TCSANOW, &raw) != 0)
        return false;
    fputs("\x1b[?1049h\x1b[2J", tty); /* the alternate screen: the shell's comes back at the end */
    fflush(tty);
    return true;
}

void screen_leave(int fd, FILE *tty)
{
    fputs("\x1b[?1049l", tty);
    fflush(tty);
    if (saved_ok)
        tcsetattr(fd, TCSANOW, &saved);
    saved_ok = false;
}

/* ---- keys ----------------------------------------------------------------------- */
static bool emit(const char *what, char *cmd, size_t n)
{
    snprintf(cmd, n, "%s", what);
    return true;
}

bool screen_input_byte(screen_input_t *in, unsigned char byte, char *cmd, size_t n)
{
    if (in->esc == 1) {
        in->esc = (byte == '[' || byte == 'O') ? 2 : 0;
        return false;
    }
    if (in->esc == 2) {
        if (byte >= '0' && byte <= '9')
            return false; /* a parameter of the sequence (ESC [ 5 ~): ignored */
        in->esc = 0;
        if (in->len == 0 && byte == 'A')
            return emit("jog up", cmd, n);
        if (in->len == 0 && byte == 'B')
            return emit("jog down", cmd, n);
        return false;
    }
    switch (byte) {
    case 0x1b: in->esc = 1; return false;
    case '\r':
    case '\n':
        in->line[in->len] = '\0';
        snprintf(cmd, n, "%s", in->line);
        in->len = 0;
        in->line[0] = '\0';
        return cmd[0] != '\0';
    case 0x7f:
    case 0x08:
        if (in->len > 0)
            in->line[--in->len] = '\0';
        return false;
    case 0x15: /* Ctrl-U */
        in->len = 0;
        in->line[0] = '\0';
        return false;
    case ' ':
        if (in->len == 0)
            return emit("stop", cmd, n);
        break;
    default:
        break;
    }
    if (byte < 0x20 || byte >= 0x7f || in->len >= SCREEN_INPUT_MAX)
        return false; /* other control bytes, and past the line's end */
    in->line[in->len++] = (char)byte;
    in->line[in->len] = '\0';
    return false;
}

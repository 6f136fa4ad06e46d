/* board_qemu.c - the controller on the emulated board, in lockstep (see board_qemu.h). */
#include "board_qemu.h"
#include <errno.h>    /* errno */
#include <fcntl.h>    /* fcntl, FD_CLOEXEC */
#include <signal.h>   /* kill, SIGKILL */
#include <stdio.h>    /* snprintf */
#include <stdlib.h>   /* getenv, strtoul */
#include <string.h>   /* strerror, strncmp, strrchr */
#include <sys/wait.h> /* waitpid */
#include <time.h>     /* nanosleep */
#include <unistd.h>   /* fork, pipe, execvp, readlink */

#define ANSWER_TIMEOUT_US 10000000U /* 10 s: a board that says nothing for so long has stopped */

void board_qemu_default_elf(char *out, size_t n)
{
    char exe[4096];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0) {
        snprintf(out, n, "build/mcu/tensile-mps2.elf");
        return;
    }
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash)
        *slash = '\0';
    snprintf(out, n, "%s/mcu/tensile-mps2.elf", exe);
}

static unsigned hex_digits(const char *s, int n, bool *ok)
{
    unsigned v = 0;
    for (int i = 0; i < n; i++) {
        char c = s[i];
        int d = c >= '0' && c <= '9' ? c - '0' : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
        if (d < 0)
            *ok = false;
        v = v << 4 | (unsigned)(d < 0 ? 0 : d);
    }
    return v;
}

/* The board's lines that are not frames: "#e" ends a tick, "#v" is a figure,
 * "#z" ends the figures; Lawicel's answers ("\r", BELL) are counted by the
 * reader. */
static void on_line(void *ctx, const char *line, size_t len)
{
    board_qemu_t *b = ctx;
    if (len == 16 && strncmp(line, "#e", 2) == 0) {
        bool ok = true;
        b->tick_clocks = hex_digits(line + 2, 6, &ok);
        b->tick_line_clocks = hex_digits(line + 8, 6, &ok);
        b->tick_state = (uint8_t)hex_digits(line + 14, 2, &ok);
        if (ok)
            b->end_of_tick = true;
    } else if (len == 2 && strncmp(line, "#b", 2) == 0) {
        b->began = true;
    } else if (strncmp(line, "#v ", 3) == 0 && b->nfigures < BOARD_QEMU_FIGURES) {
        board_figure_t *f = &b->figures[b->nfigures];
        if (sscanf(line + 3, "%31s %u", f->name, &f->value) == 2)
            b->nfigures++;
    } else if (len == 2 && strncmp(line, "#z", 2) == 0) {
        b->figures_done = true;
    }
}

int board_qemu_start(board_qemu_t *b, const char *elf, char *err, size_t err_len)
{
    memset(b, 0, sizeof *b);
    b->pid = -1;
    if (access(elf, R_OK) != 0) {
        snprintf(err, err_len, "the board's firmware %s: %s (make firmware-arm)", elf, strerror(errno));
        return -1;
    }
    const char *qemu = getenv("TENSILE_QEMU");
    if (qemu == NULL || qemu[0] == '\0')
        qemu = "qemu-system-arm";
    int down[2], up[2], gate[2]; /* host -> board, board -> host, exec's verdict */
    if (pipe(down) != 0 || pipe(up) != 0 || pipe(gate) != 0) {
        snprintf(err, err_len, "pipe: %s", strerror(errno));
        return -1;
    }
    fcntl(gate[1], F_SETFD, FD_CLOEXEC);
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(err, err_len, "fork: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        dup2(down[0], STDIN_FILENO);
        dup2(up[1], STDOUT_FILENO);
        close(down[0]); close(down[1]); close(up[0]); close(up[1]); close(gate[0]);
        /* The board's clock is its instruction count: the same run, the same
         * clocks, whatever the host's load. */
        char *argv[] = { (char *)qemu, "-M", "mps2-an385", "-display", "none", "-monitor", "none",
                         "-serial", "stdio", "-semihosting-config", "enable=on,target=native",
                         "-icount", "shift=0,sleep=off", "-kernel", (char *)elf, NULL };
        execvp(qemu, argv);
        int e = errno;
        ssize_t w = write(gate[1], &e, sizeof e);
        (void)w;
        _exit(127);
    }
    close(down[0]); close(up[1]); close(gate[1]);
    int exec_errno = 0;
    ssize_t got = read(gate[0], &exec_errno, sizeof exec_errno);
    close(gate[0]);
    if (got == (ssize_t)sizeof exec_errno) {
        waitpid(pid, NULL, 0);
        close(down[1]); close(up[0]);
        snprintf(err, err_len, "%s: %s (apt-get install qemu-system-arm)", qemu, strerror(exec_errno));
        return -1;
    }
    const char *noise = getenv("TENSILE_QEMU_NOISE");
    if (noise != NULL)
        b->noise_every = (uint32_t)strtoul(noise, NULL, 10);
    b->pid = pid;
    b->to_board = down[1];
    b->from_board = up[0];
    can_slcan_open(&b->line, b->from_board, b->to_board, "qemu-mps2-an385");
    can_slcan_on_line(&b->line, on_line, b);
    return 0;
}

void board_qemu_attach(board_qemu_t *b, int rfd, int wfd, const char *name)
{
    memset(b, 0, sizeof *b);
    b->pid = -1;
    b->began = true; /* a running board: every frame counts */
    b->to_board = wfd;
    b->from_board = rfd;
    can_slcan_open(&b->line, rfd, wfd, name);
    can_slcan_on_line(&b->line, on_line, b);
}

static int fail(board_qemu_t *b, const char *what)
{
    if (b->error[0] == '\0')
        snprintf(b->error, sizeof b->error, "%s", what);
    return -1;
}

static int command(board_qemu_t *b, const char *text)
{
    if (can_slcan_write(&b->line, text, strlen(text)) != 0)
        return fail(b, "cannot write to the board's serial line");
    return 0;
}

/* Relay the board's frames onto bus until done says the answer is whole;
 * frames before "#b" (the paced board's, before it heard "#i") are dropped. */
static int read_answer(board_qemu_t *b, can_port_t *bus, const bool *done)
{
    can_port_t *port = &b->line.port;
    while (!*done) {
        struct can_frame f;
        can_status_t st = can_recv(port, &f);
        if (st == CAN_OK) {
            if (bus && b->began)
                (void)can_send(bus, &f);
            continue;
        }
        if (st == CAN_EIO)
            return fail(b, b->line.eof ? "the board's serial line closed (qemu ended)" : "the board's serial line failed");
        if (*done)
            break;
        if (can_wait(port, ANSWER_TIMEOUT_US) != CAN_OK)
            return fail(b, "the board did not answer within 10 s");
    }
    b->bells = b->line.reader.stats.bells;
    return 0;
}


int board_qemu_power_on(board_qemu_t *b, can_port_t *bus)
{
    b->end_of_tick = false;
    b->bus_off = false; /* hal_sim_attach() on the board clears it */
    if (command(b, "#i\r") != 0)
        return -1;
    return read_answer(b, bus, &b->end_of_tick);
}

/* Corrupted lines, one of each kind the board must reject (and answer with
 * BELL, but for the overlong one, which it drops unread): bad hex, a length
 * that is not its dlc's, dlc 9, a 29-bit id above 0x1FFFFFFF, a line cut in
 * half, a line of 100 characters. Whole lines: the frames around them stay
 * whole, so the run must stay the same. */
static int send_noise(board_qemu_t *b)
{
    static const char noise[] = "t18G8000000000000000\r"
                                "t1823AABB\r"
                                "t182900000000000000000\r"
                                "T200000000\r"
                                "t1828000\r"
                                "AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA\r";
    if (can_slcan_write(&b->line, noise, sizeof noise - 1) != 0)
        return fail(b, "cannot write to the board's serial line");
    b->noise_lines += BOARD_QEMU_NOISE_LINES;
    return 0;
}

int board_qemu_tick(board_qemu_t *b, can_port_t *bus, bool bus_off)
{
    struct can_frame f;
    uint32_t frames = 0;
    if (bus_off != b->bus_off) { /* the runner's injected bus-off, on the board's HAL */
        if (command(b, bus_off ? "#o1\r" : "#o0\r") != 0)
            return -1;
        b->bus_off = bus_off;
    }
    if (b->noise_every > 0 && b->ticks % b->noise_every == 0 && send_noise(b) != 0)
        return -1;
    while (can_recv(bus, &f) == CAN_OK) {
        if (++frames > BOARD_QEMU_FRAMES_PER_TICK)
            return fail(b, "more frames for the controller in one tick than the board's queue holds");
        if (can_send(&b->line.port, &f) != CAN_OK)
            return fail(b, "cannot write a frame to the board's serial line");
    }
    if (frames > b->frames_in_max)
        b->frames_in_max = frames;
    b->end_of_tick = false;
    if (command(b, "#t\r") != 0 || read_answer(b, bus, &b->end_of_tick) != 0)
        return -1;
    b->ticks++;
    b->clocks_sum += b->tick_clocks;
    b->line_clocks_sum += b->tick_line_clocks;
    if (b->tick_clocks > b->clocks_max) {
        b->clocks_max = b->tick_clocks;
        b->worst_tick = b->ticks;
        b->worst_state = b->tick_state;
        b->worst_line_clocks = b->tick_line_clocks;
    }
    return 0;
}

int board_qemu_read_figures(board_qemu_t *b, can_port_t *bus)
{
    b->figures_done = false;
    b->nfigures = 0;
    if (command(b, "#s\r") != 0)
        return -1;
    return read_answer(b, bus, &b->figures_done);
}

bool board_qemu_figure(const board_qemu_t *b, const char *name, uint32_t *value)
{
    for (size_t i = 0; i < b->nfigures; i++)
        if (strcmp(b->figures[i].name, name) == 0) {
            *value = b->figures[i].value;
            return true;
        }
    return false;
}

int board_qemu_stop(board_qemu_t *b)
{
    if (b->pid <= 0)
        return -1;
    (void)command(b, "#q\r");
    int status = 0;
    pid_t done = 0;
    for (int i = 0; i < 200 && (done = waitpid(b->pid, &status, WNOHANG)) == 0; i++) {
        struct timespec ts = { 0, 10000000 };
        nanosleep(&ts, NULL);
    }
    if (done == 0) { /* 2 s: stop it */
        kill(b->pid, SIGKILL);
        done = waitpid(b->pid, &status, 0);
    }
    close(b->to_board);
    close(b->from_board);
    b->pid = -1;
    return done > 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

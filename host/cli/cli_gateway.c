/* cli_gateway.c - `tensile gateway`: the board's serial line (SLCAN) onto a bus.
 *
 * What slcand does for SocketCAN, onto any bus of the project: the frames the
 * board writes as SLCAN lines on its UART go onto --bus, the bus's frames go
 * down the line, until SIGTERM/SIGINT or --duration. The serial line is qemu's
 * (`-serial unix:PATH,server=on` or `-serial tcp:...`, or `-serial pty`), or a
 * real board's adapter (a tty). At the end it asks the board for its figures
 * ("#s", docs/mcu.md) and prints them with its own, one `NAME VALUE [UNIT]`
 * line each, the tick lateness and missed ticks as `tensile firmware` prints
 * them. */
#include <errno.h>                  /* errno */
#include <fcntl.h>                  /* open */
#include <getopt.h>                 /* getopt_long */
#include <netdb.h>                  /* getaddrinfo */
#include <poll.h>                   /* poll */
#include <stdio.h>                  /* fprintf, printf */
#include <string.h>                 /* strncmp, strerror */
#include <sys/socket.h>             /* socket, connect */
#include <sys/un.h>                 /* struct sockaddr_un */
#include <termios.h>                /* cfmakeraw */
#include <time.h>                   /* clock_gettime */
#include <unistd.h>                 /* close */
#include "hal/can_open.h"           /* can_open, can_link_t */
#include "cli.h"                    /* exit codes, cli_gateway */
#include "cli_options.h"            /* cli_parse_number, cli_catch_stop_signals */
#include "host/lockstep/board_qemu.h" /* board_qemu_attach, board_qemu_read_figures */

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A socket connected to host:port or to a unix path, retried for up to
 * wait_s while qemu comes up; -1 with errno. */
static int connect_retry(const char *endpoint, double wait_s)
{
    const double give_up = now_s() + wait_s;
    for (;;) {
        int fd = -1, err = 0;
        if (strncmp(endpoint, "unix:", 5) == 0) {
            struct sockaddr_un a = { .sun_family = AF_UNIX };
            if (strlen(endpoint + 5) >= sizeof a.sun_path) {
                errno = ENAMETOOLONG;
                return -1;
            }
            strcpy(a.sun_path, endpoint + 5);
            fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
            if (fd >= 0 && connect(fd, (struct sockaddr *)&a, sizeof a) == 0)
                return fd;
            err = errno;
        } else { /* tcp:HOST:PORT */
            char host[256];
            const char *spec = endpoint + 4, *colon = strrchr(spec, ':');
            if (colon == NULL || (size_t)(colon - spec) >= sizeof host) {
                errno = EINVAL;
                return -1;
            }
            memcpy(host, spec, (size_t)(colon - spec));
            host[colon - spec] = '\0';
            struct addrinfo hints = { .ai_socktype = SOCK_STREAM }, *res = NULL;
            if (getaddrinfo(host, colon + 1, &hints, &res) != 0) {
                errno = EINVAL;
                return -1;
            }
            fd = socket(res->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
            if (fd >= 0 && connect(fd, res->ai_addr, res->ai_addrlen) == 0) {
                freeaddrinfo(res);
                return fd;
            }
            err = errno;
            freeaddrinfo(res);
        }
        if (fd >= 0)
            close(fd);
        if (now_s() >= give_up || (err != ENOENT && err != ECONNREFUSED)) {
            errno = err;
            return -1;
        }
        struct timespec ts = { 0, 50000000 };
        nanosleep(&ts, NULL);
    }
}

/* The serial endpoint: unix:PATH, tcp:HOST:PORT, or a device (a pty, a tty:
 * raw, 115200 8N1). -1 with errno. */
static int serial_open(const char *endpoint)
{
    if (strncmp(endpoint, "unix:", 5) == 0 || strncmp(endpoint, "tcp:", 4) == 0)
        return connect_retry(endpoint, 5.0);
    int fd = open(endpoint, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (fd >= 0 && isatty(fd)) {
        struct termios t;
        if (tcgetattr(fd, &t) == 0) {
            cfmakeraw(&t);
            cfsetispeed(&t, B115200);
            cfsetospeed(&t, B115200);
            tcsetattr(fd, TCSANOW, &t);
        }
    }
    return fd;
}

/* The descriptor a bus's frames arrive on, for poll. */
static int bus_fd(const can_link_t *link)
{
    switch (link->spec.kind) {
    case CAN_LINK_UDP: return link->b.udp.rx_fd;
    case CAN_LINK_SOCKETCAN: return link->b.socketcan.fd;
    default: return -1;
    }
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: tensile gateway --serial ENDPOINT --bus NAME [--rate HZ] [--duration S]\n\n"
            "Bridges a controller board's serial line, CAN frames as SLCAN (Lawicel) lines,\n"
            "onto a bus, both ways, as slcand does for SocketCAN; at the end prints its\n"
            "counters and the board's figures (tick lateness, missed ticks, SLCAN lines\n"
            "rejected, stack high-water mark; docs/mcu.md).\n\n"
            "  --serial ENDPOINT  unix:PATH (qemu -serial unix:PATH,server=on), tcp:HOST:PORT,\n"
            "                     or a device (qemu -serial pty's /dev/pts/N, a tty)\n"
            "  --bus NAME         socketcan:IFACE, udp, udp6, udp:GROUP[:PORT] (docs/transports.md);\n"
            "                     not mem: the in-process bus is tensile run's\n"
            "  --rate HZ          ask the board to tick HZ times a second (1..1000; each tick is\n"
            "                     1 ms of machine time whatever the rate), as tensile firmware\n"
            "                     --rate: qemu's UART takes one byte at a time, too slow for\n"
            "                     1 kHz of sensor frames (docs/mcu.md)\n"
            "  --duration S       stop after S seconds (default: until SIGTERM/SIGINT)\n");
}

int cli_gateway(int argc, char **argv)
{
    static const struct option options[] = {
        { "serial", required_argument, NULL, 's' }, { "bus", required_argument, NULL, 'b' },
        { "duration", required_argument, NULL, 'd' }, { "help", no_argument, NULL, 'h' },
        { "rate", required_argument, NULL, 'r' },
        { 0, 0, 0, 0 },
    };
    const char *serial = NULL, *bus = NULL;
    double duration_s = 0.0, rate_hz = 0.0;
    int opt;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "s:b:d:r:h", options, NULL)) != -1) {
        switch (opt) {
        case 's': serial = optarg; break;
        case 'b': bus = optarg; break;
        case 'd':
            if (!cli_parse_number("gateway", "--duration", optarg, 0.001, 1e7, &duration_s))
                return CLI_EXIT_USAGE;
            break;
        case 'r':
            if (!cli_parse_number("gateway", "--rate", optarg, 1, 1000, &rate_hz) || rate_hz != (int)rate_hz) {
                if (rate_hz != (int)rate_hz)
                    fprintf(stderr, "tensile gateway: --rate %s: a whole number of ticks per second\n", optarg);
                return CLI_EXIT_USAGE;
            }
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default:
            return cli_bad_option("gateway", argv, usage);
        }
    }
    if (serial == NULL || bus == NULL || optind < argc) {
        fprintf(stderr, "tensile gateway: %s\n", optind < argc ? "unexpected argument" : "--serial and --bus are required");
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    static can_link_t link;
    can_open_status_t st = can_open(&link, bus, NULL, "gateway");
    if (st != CAN_OPEN_OK) {
        fprintf(stderr, "tensile gateway: --bus %s: %s%s%s\n", bus, can_open_status_name(st),
                st == CAN_OPEN_E_SYS ? ": " : "", st == CAN_OPEN_E_SYS ? strerror(link.sys_errno) : "");
        return CLI_EXIT_USAGE;
    }
    int fd = serial_open(serial);
    if (fd < 0) {
        fprintf(stderr, "tensile gateway: --serial %s: %s\n", serial, strerror(errno));
        can_close(&link);
        return CLI_EXIT_USAGE;
    }
    static board_qemu_t board;
    board_qemu_attach(&board, fd, fd, serial);
    can_port_t *line = &board.line.port, *port = link.port;
    cli_catch_stop_signals();
    if (rate_hz > 0) {
        char cmd[16];
        int n = snprintf(cmd, sizeof cmd, "#r%d\r", (int)rate_hz);
        if (can_slcan_write(&board.line, cmd, (size_t)n) != 0) {
            fprintf(stderr, "tensile gateway: --serial %s: %s\n", serial, strerror(board.line.sys_errno));
            close(fd);
            can_close(&link);
            return CLI_EXIT_USAGE;
        }
    }

    const double end_s = duration_s > 0 ? now_s() + duration_s : 0.0;
    uint64_t to_bus = 0, to_board = 0;
    int rc = CLI_EXIT_OK;
    while (!cli_stop_signal() && (end_s == 0.0 || now_s() < end_s)) {
        struct pollfd pfd[2] = { { .fd = fd, .events = POLLIN }, { .fd = bus_fd(&link), .events = POLLIN } };
        if (poll(pfd, pfd[1].fd >= 0 ? 2 : 1, 100) < 0 && errno != EINTR)
            break;
        struct can_frame f;
        can_status_t got;
        while ((got = can_recv(line, &f)) == CAN_OK)
            if (can_send(port, &f) == CAN_OK)
                to_bus++;
        if (got == CAN_EIO) {
            fprintf(stderr, "tensile gateway: the serial line %s\n", board.line.eof ? "closed" : "failed");
            rc = CLI_EXIT_TEST_FAILED;
            break;
        }
        while (can_recv(port, &f) == CAN_OK)
            if (can_send(line, &f) == CAN_OK)
                to_board++;
    }

    const char *who = "gateway";
    printf("%s: serial %s\n%s: bus %s\n", who, serial, who, port->name);
    printf("%s: frames_to_bus %llu\n%s: frames_to_board %llu\n", who, (unsigned long long)to_bus, who,
           (unsigned long long)to_board);
    printf("%s: slcan_rejected %u lines (from the board)\n%s: board_refusals %u (BELL answers)\n", who,
           can_slcan_rejected(&board.line), who, board.line.reader.stats.bells);
    if (rc == CLI_EXIT_OK && board_qemu_read_figures(&board, port) == 0) {
        uint32_t v;
        static const char *const us[] = { "tick_lateness_p50", "tick_lateness_p99", "tick_lateness_max" };
        char name[40];
        for (size_t i = 0; i < sizeof us / sizeof us[0]; i++) {
            snprintf(name, sizeof name, "%s_us", us[i]);
            if (board_qemu_figure(&board, name, &v))
                printf("mcu: %s %u us\n", us[i], v);
        }
        for (size_t i = 0; i < board.nfigures; i++)
            if (strncmp(board.figures[i].name, "tick_lateness_", 14) != 0)
                printf("mcu: %s %u\n", board.figures[i].name, board.figures[i].value);
    } else if (rc == CLI_EXIT_OK) {
        fprintf(stderr, "tensile gateway: no figures from the board: %s\n", board.error);
    }
    close(fd);
    can_close(&link);
    return rc;
}

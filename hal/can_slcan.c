/* can_slcan.c - a CAN port on an SLCAN serial line (see can_slcan.h). */
#define _GNU_SOURCE /* ppoll (can_fd_wait.h) */
#include "can_slcan.h"
#include <errno.h>        /* errno, EAGAIN, EINTR */
#include <fcntl.h>        /* fcntl, O_NONBLOCK */
#include <poll.h>         /* poll */
#include <unistd.h>       /* read, write */
#include "can_fd_wait.h"  /* can_fd_wait */

static can_status_t slcan_send(can_port_t *port, const struct can_frame *frame)
{
    can_slcan_t *s = port->backend;
    char line[SLCAN_FRAME_TEXT_MAX];
    size_t n = can_frame_valid(frame) ? slcan_encode(frame, line) : 0;
    if (n == 0) {
        port->stats.tx_rejected++;
        return CAN_EINVAL;
    }
    if (can_slcan_write(s, line, n) != 0)
        return CAN_EIO;
    port->stats.tx_frames++;
    return CAN_OK;
}

/* The next complete line from what has been read, or false. */
static bool next_line(can_slcan_t *s)
{
    bool line = false;
    while (!line && s->in_pos < s->in_len)
        line = slcan_reader_push(&s->reader, s->in[s->in_pos++]);
    /* an overlong line is a malformed frame to the port's counters too */
    s->port.stats.rx_malformed += s->reader.stats.overlong - s->overlong_counted;
    s->overlong_counted = s->reader.stats.overlong;
    return line;
}

static can_status_t slcan_recv(can_port_t *port, struct can_frame *frame)
{
    can_slcan_t *s = port->backend;
    for (;;) {
        while (next_line(s)) {
            slcan_status_t st = slcan_decode(s->reader.line, s->reader.len, frame);
            slcan_line_stats_add(&s->lines, st);
            if (st == SLCAN_OK) {
                port->stats.rx_frames++;
                return CAN_OK;
            }
            if (st == SLCAN_COMMAND) {
                if (s->on_line)
                    s->on_line(s->ctx, s->reader.line, s->reader.len);
            } else {
                port->stats.rx_malformed++;
            }
        }
        if (s->eof)
            return CAN_EIO;
        ssize_t got = read(s->rfd, s->in, sizeof s->in);
        if (got > 0) {
            s->in_len = (size_t)got;
            s->in_pos = 0;
            continue;
        }
        if (got == 0) {
            s->eof = true;
            return CAN_EIO;
        }
        if (errno == EINTR)
            continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK)
            return CAN_EMPTY;
        s->sys_errno = errno;
        return CAN_EIO;
    }
}

static can_status_t slcan_wait(can_port_t *port, uint32_t timeout_us)
{
    can_slcan_t *s = port->backend;
    if (s->in_pos < s->in_len || s->eof)
        return CAN_OK; /* bytes to go through, or an end to report */
    return can_fd_wait(s->rfd, timeout_us);
}

static const can_port_ops_t slcan_ops = { .send = slcan_send, .recv = slcan_recv, .wait = slcan_wait };

void can_slcan_open(can_slcan_t *s, int rfd, int wfd, const char *name)
{
    *s = (can_slcan_t){ 0 };
    s->rfd = rfd;
    s->wfd = wfd;
    s->port.ops = &slcan_ops;
    s->port.backend = s;
    s->port.name = name;
    slcan_reader_init(&s->reader);
    fcntl(rfd, F_SETFL, fcntl(rfd, F_GETFL) | O_NONBLOCK);
    fcntl(wfd, F_SETFL, fcntl(wfd, F_GETFL) | O_NONBLOCK);
}

void can_slcan_on_line(can_slcan_t *s, can_slcan_line_fn fn, void *ctx)
{
    s->on_line = fn;
    s->ctx = ctx;
}

int can_slcan_write(can_slcan_t *s, const char *text, size_t len)
{
    size_t done = 0;
    while (done < len) {
        ssize_t n = write(s->wfd, text + done, len - done);
        if (n > 0) {
            done += (size_t)n;
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            /* The line is full: wait for the other end to read (1 s at most
             * each time; a reader that never reads is an error). */
            struct pollfd pfd = { .fd = s->wfd, .events = POLLOUT };
            if (poll(&pfd, 1, 1000) > 0)
                continue;
            errno = ETIMEDOUT;
        }
        s->sys_errno = n < 0 ? errno : EIO;
        return -1;
    }
    return 0;
}

uint32_t can_slcan_rejected(const can_slcan_t *s)
{
    return slcan_rejected(&s->lines, &s->reader.stats);
}

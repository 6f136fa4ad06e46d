/* can_slcan.h - a CAN port on a serial line that speaks SLCAN (Lawicel): the
 * host's end of the board's UART (hal/mps2/), as slcand is a SocketCAN end.
 *
 * The line is any pair of file descriptors: a pty, a socket to qemu's
 * chardev, or the pipes to a qemu child's stdio (both may be one descriptor).
 * send writes the frame's line at once (waiting while the line is full);
 * receive reads what has come, without blocking, and hands out frames in
 * order. A line that is not a frame is a command or the board's answer: it
 * goes to the on_line callback (the lockstep driver reads the board's '#'
 * lines so), or is counted. A malformed frame line (bad hex, a wrong length
 * for its dlc, dlc > 8, an id out of range, a line over SLCAN_LINE_MAX) is
 * counted in lines/reader and in the port's rx_malformed, and dropped. */
#ifndef CAN_SLCAN_H
#define CAN_SLCAN_H

#include <stdbool.h>  /* bool */
#include <stddef.h>   /* size_t */
#include <stdint.h>   /* uint8_t, uint32_t */
#include "can_port.h" /* can_port_t */
#include "slcan.h"    /* slcan_reader_t, slcan_line_stats_t */

/* A line that is not a frame: the text (NUL-terminated) and its length. */
typedef void (*can_slcan_line_fn)(void *ctx, const char *line, size_t len);

typedef struct {
    can_port_t port;
    int rfd, wfd;
    slcan_reader_t reader;
    slcan_line_stats_t lines;
    uint8_t in[4096];      /* bytes read, not yet through the reader */
    size_t in_len, in_pos;
    uint32_t overlong_counted; /* of reader.stats.overlong, in port.stats.rx_malformed */
    bool eof;              /* the other end closed */
    int sys_errno;         /* the last read or write error */
    can_slcan_line_fn on_line;
    void *ctx;
} can_slcan_t;

/* rfd, wfd: set non-blocking here. name names the port (can_port_t.name). */
void can_slcan_open(can_slcan_t *s, int rfd, int wfd, const char *name);
void can_slcan_on_line(can_slcan_t *s, can_slcan_line_fn fn, void *ctx);
/* Write raw text (a command: "#t\r", "O\r"); 0, or -1 with s->sys_errno. */
int can_slcan_write(can_slcan_t *s, const char *text, size_t len);
/* Every frame line rejected and every overlong line. */
uint32_t can_slcan_rejected(const can_slcan_t *s);

#endif /* CAN_SLCAN_H */

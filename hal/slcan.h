/* slcan.h - CAN frames as SLCAN (Lawicel) text lines, both ways, for a serial line.
 *
 * The format that can-utils' slcand and python-can's `slcan` interface speak:
 *   tIIILDD..\r        standard frame: 3 hex digits of id, dlc 0..8, 2*dlc hex digits
 *   TIIIIIIIILDD..\r   extended frame: 8 hex digits of id
 *   rIIIL\r  RIIIIIIIIL\r   remote frames (no data)
 * Any other line is a command (O, C, S6, V, ... and the board's '#' lines,
 * docs/mcu.md) for the caller. The board (hal/mps2/) and the host's serial
 * port (can_slcan.c) share this code, so both sides read and write the same
 * text. Freestanding: no libc call, no static state. */
#ifndef SLCAN_H
#define SLCAN_H

#include <stdbool.h>         /* bool */
#include <stddef.h>          /* size_t */
#include <stdint.h>          /* uint8_t, uint32_t */
#include "proto/can_frame.h" /* struct can_frame */

/* The longest line either side accepts, without its terminator: an extended
 * frame with 8 bytes is 26 characters, the board's '#' lines stay under 64.
 * A longer line is dropped whole (up to its terminator) and counted. */
#define SLCAN_LINE_MAX 64U
/* Room for one encoded frame and its '\r'. */
#define SLCAN_FRAME_TEXT_MAX 28U

typedef enum {
    SLCAN_OK = 0,          /* a frame */
    SLCAN_COMMAND = 1,     /* not a frame line: the caller's to read */
    SLCAN_E_HEX = -1,      /* a character that is not a hex digit where one must be */
    SLCAN_E_LENGTH = -2,   /* too short or too long for its dlc */
    SLCAN_E_DLC = -3,      /* dlc above 8 */
    SLCAN_E_ID = -4,       /* an 11-bit id above 0x7FF, a 29-bit one above 0x1FFFFFFF */
    SLCAN_E_EMPTY = -5,    /* an empty line */
} slcan_status_t;

/* Decode one line (without its terminator) into a frame. */
slcan_status_t slcan_decode(const char *line, size_t len, struct can_frame *frame);

/* Encode a valid frame as one line with its '\r' into out (at least
 * SLCAN_FRAME_TEXT_MAX bytes); returns the length, or 0 for a frame that has
 * no SLCAN form (dlc > 8, an error frame, an id out of range). */
size_t slcan_encode(const struct can_frame *frame, char *out);

/* Does the frame have an SLCAN form? (what slcan_encode refuses with 0) */
static inline bool slcan_frame_ok(const struct can_frame *frame)
{
    const bool extended = (frame->can_id & CAN_EFF_FLAG) != 0;
    return frame->can_dlc <= CAN_MAX_DLEN && !(frame->can_id & CAN_ERR_FLAG) &&
           (extended || (frame->can_id & ~(CAN_RTR_FLAG)) <= CAN_SFF_MASK);
}

/* The one definition of the line's text: each character of a frame that
 * passes slcan_frame_ok, '\r' last, goes to put(sink, c); returns the count.
 * Inline, so that a sink known where it is called (slcan_encode's buffer, the
 * board's UART transmit register, hal/mps2/mps2_port.c) is inlined into the
 * loop: the board writes the text straight to its UART, with no buffer and no
 * call per character (docs/mcu.md, "How instructions are counted"). */
static inline size_t slcan_emit(const struct can_frame *frame, void (*put)(void *sink, char c), void *sink)
{
    static const char digits[16] = { '0', '1', '2', '3', '4', '5', '6', '7',
                                     '8', '9', 'A', 'B', 'C', 'D', 'E', 'F' };
    const bool extended = (frame->can_id & CAN_EFF_FLAG) != 0;
    const bool remote = (frame->can_id & CAN_RTR_FLAG) != 0;
    const uint32_t id = frame->can_id & (extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    put(sink, extended ? (remote ? 'R' : 'T') : (remote ? 'r' : 't'));
    for (int shift = extended ? 28 : 8; shift >= 0; shift -= 4)
        put(sink, digits[(id >> shift) & 0xFU]);
    const uint32_t dlc = frame->can_dlc;
    put(sink, (char)('0' + dlc));
    size_t n = (extended ? 10U : 5U) + 1U;
    if (!remote) {
        for (uint32_t i = 0; i < dlc; i++) {
            const uint8_t byte = frame->data[i];
            put(sink, digits[byte >> 4]);
            put(sink, digits[byte & 0xFU]);
        }
        n += 2U * dlc;
    }
    put(sink, '\r');
    return n;
}

/* Lines out of a byte stream: '\r' or '\n' ends a line (empty lines are
 * skipped), BELL ('\a', an adapter's "error") is counted and dropped. */
typedef struct {
    uint32_t lines;    /* complete lines handed out */
    uint32_t overlong; /* lines longer than SLCAN_LINE_MAX, dropped */
    uint32_t bells;    /* BELL bytes seen */
} slcan_reader_stats_t;

typedef struct {
    char line[SLCAN_LINE_MAX + 1]; /* the line so far; NUL-terminated when handed out */
    uint32_t len;
    bool overlong;                 /* past SLCAN_LINE_MAX: skip to the terminator */
    bool complete;                 /* line holds a line handed out; the next byte starts another */
    slcan_reader_stats_t stats;
} slcan_reader_t;

void slcan_reader_init(slcan_reader_t *reader);
/* Feed one byte; true when it completed a line, then in reader->line
 * (reader->len characters) until the next call. */
bool slcan_reader_push(slcan_reader_t *reader, uint8_t byte);

/* Counts of what the lines turned out to be, kept by whoever reads them. */
typedef struct {
    uint32_t frames;       /* good frame lines */
    uint32_t bad_hex;      /* SLCAN_E_HEX */
    uint32_t bad_length;   /* SLCAN_E_LENGTH */
    uint32_t bad_dlc;      /* SLCAN_E_DLC */
    uint32_t bad_id;       /* SLCAN_E_ID */
    uint32_t commands;     /* lines that were commands */
} slcan_line_stats_t;

/* Count one decode outcome. */
void slcan_line_stats_add(slcan_line_stats_t *stats, slcan_status_t status);
/* Every rejected frame line (hex, length, dlc, id) and overlong line. */
uint32_t slcan_rejected(const slcan_line_stats_t *lines, const slcan_reader_stats_t *reader);

#endif /* SLCAN_H */

/* fuzz_slcan.c - the SLCAN (Lawicel) line reader and decoder (hal/slcan.c) on any bytes.
 *
 * The bytes are a serial stream: the reader cuts lines out of it (never one
 * longer than SLCAN_LINE_MAX, NUL-terminated), the decoder turns each into a
 * frame, a command, or a refusal. A frame it takes is a valid CAN frame, and
 * its encoding decodes back to the same frame (the board and the host read
 * each other's text); a refused line never leaves a frame half-written that
 * the caller could use (the status says so). */
#include <stdint.h>      /* uint8_t */
#include <stdlib.h>      /* abort */
#include <string.h>      /* memcmp, memcpy, memset */
#include "hal/slcan.h"   /* slcan_reader_*, slcan_decode, slcan_encode */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_line(const char *line, size_t len)
{
    struct can_frame f, back;
    memset(&f, 0, sizeof f);
    slcan_status_t st = slcan_decode(line, len, &f);
    if (st != SLCAN_OK)
        return;
    if (f.can_dlc > 8)
        abort(); /* a frame it takes is a CAN frame */
    char text[SLCAN_FRAME_TEXT_MAX];
    size_t n = slcan_encode(&f, text);
    if (n == 0 || n > SLCAN_FRAME_TEXT_MAX || text[n - 1] != '\r')
        abort(); /* ... and has an SLCAN form */
    memset(&back, 0, sizeof back);
    if (slcan_decode(text, n - 1, &back) != SLCAN_OK)
        abort();
    if (back.can_id != f.can_id || back.can_dlc != f.can_dlc ||
        memcmp(back.data, f.data, f.can_dlc) != 0)
        abort(); /* the round trip */
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    slcan_reader_t r;
    slcan_reader_init(&r);
    for (size_t i = 0; i < size; i++) {
        if (!slcan_reader_push(&r, data[i]))
            continue;
        size_t len = r.len;
        if (len == 0 || len > SLCAN_LINE_MAX || r.line[len] != '\0')
            abort(); /* a line handed out: never empty or overlong, NUL-terminated
                      * (a NUL byte inside is the line's: the decoder goes by length) */
        check_line(r.line, len);
    }
    /* and the whole input as one line, as a caller with its own framing has it */
    if (size <= SLCAN_LINE_MAX) {
        char line[SLCAN_LINE_MAX + 1];
        memcpy(line, data, size);
        line[size] = '\0';
        check_line(line, size);
    }
    return 0;
}

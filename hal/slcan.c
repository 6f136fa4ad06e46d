/* slcan.c - SLCAN (Lawicel) lines to frames and back (see slcan.h). */
#include "slcan.h"

/* 0..15, or -1 for a character that is not a hex digit (either case: the
 * Lawicel text is upper case, some tools write lower). */
static int hex_value(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

/* n hex digits at text into *value; false on a bad digit. */
static bool hex_field(const char *text, size_t n, uint32_t *value)
{
    uint32_t v = 0;
    for (size_t i = 0; i < n; i++) {
        int d = hex_value(text[i]);
        if (d < 0)
            return false;
        v = (v << 4) | (uint32_t)d;
    }
    *value = v;
    return true;
}

slcan_status_t slcan_decode(const char *line, size_t len, struct can_frame *frame)
{
    if (len == 0)
        return SLCAN_E_EMPTY;
    const char kind = line[0];
    const bool extended = kind == 'T' || kind == 'R';
    const bool remote = kind == 'r' || kind == 'R';
    if (kind != 't' && kind != 'T' && !remote)
        return SLCAN_COMMAND;
    const size_t id_digits = extended ? 8U : 3U;
    if (len < 1U + id_digits + 1U)
        return SLCAN_E_LENGTH;
    uint32_t id;
    if (!hex_field(line + 1, id_digits, &id))
        return SLCAN_E_HEX;
    const char dlc_char = line[1 + id_digits];
    if (dlc_char < '0' || dlc_char > '9')
        return SLCAN_E_HEX; /* the dlc is one decimal digit */
    const uint32_t dlc = (uint32_t)(dlc_char - '0');
    if (dlc > CAN_MAX_DLEN)
        return SLCAN_E_DLC;
    const size_t want = 1U + id_digits + 1U + (remote ? 0U : 2U * dlc);
    if (len != want)
        return SLCAN_E_LENGTH;
    if (id > (extended ? CAN_EFF_MASK : CAN_SFF_MASK))
        return SLCAN_E_ID;
    *frame = (struct can_frame){ 0 };
    frame->can_id = id | (extended ? CAN_EFF_FLAG : 0U) | (remote ? CAN_RTR_FLAG : 0U);
    frame->can_dlc = (uint8_t)dlc;
    if (!remote) {
        const char *data = line + 2 + id_digits;
        for (uint32_t i = 0; i < dlc; i++) {
            uint32_t byte;
            if (!hex_field(data + 2 * i, 2, &byte))
                return SLCAN_E_HEX;
            frame->data[i] = (uint8_t)byte;
        }
    }
    return SLCAN_OK;
}

/* slcan_emit's sink: the next byte of the caller's buffer */
static void put_buffer(void *sink, char c)
{
    char **at = sink;
    *(*at)++ = c;
}

size_t slcan_encode(const struct can_frame *frame, char *out)
{
    if (!slcan_frame_ok(frame))
        return 0;
    return slcan_emit(frame, put_buffer, &out);
}

void slcan_reader_init(slcan_reader_t *reader)
{
    *reader = (slcan_reader_t){ 0 };
}

bool slcan_reader_push(slcan_reader_t *reader, uint8_t byte)
{
    if (reader->complete) { /* the line handed out last time is done with */
        reader->complete = false;
        reader->len = 0;
    }
    if (byte == '\a') {
        reader->stats.bells++;
        return false;
    }
    if (byte == '\r' || byte == '\n') {
        if (reader->overlong) { /* the end of a line already dropped */
            reader->overlong = false;
            reader->len = 0;
            return false;
        }
        if (reader->len == 0)
            return false;
        reader->line[reader->len] = '\0';
        reader->complete = true;
        reader->stats.lines++;
        return true;
    }
    if (reader->overlong)
        return false;
    if (reader->len >= SLCAN_LINE_MAX) {
        reader->overlong = true;
        reader->stats.overlong++;
        return false;
    }
    reader->line[reader->len++] = (char)byte;
    return false;
}

void slcan_line_stats_add(slcan_line_stats_t *stats, slcan_status_t status)
{
    switch (status) {
    case SLCAN_OK: stats->frames++; break;
    case SLCAN_COMMAND: stats->commands++; break;
    case SLCAN_E_HEX: stats->bad_hex++; break;
    case SLCAN_E_DLC: stats->bad_dlc++; break;
    case SLCAN_E_ID: stats->bad_id++; break;
    case SLCAN_E_LENGTH:
    case SLCAN_E_EMPTY: stats->bad_length++; break;
    }
}

uint32_t slcan_rejected(const slcan_line_stats_t *lines, const slcan_reader_stats_t *reader)
{
    return lines->bad_hex + lines->bad_length + lines->bad_dlc + lines->bad_id + reader->overlong;
}

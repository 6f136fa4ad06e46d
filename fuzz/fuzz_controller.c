/* fuzz_controller.c - the controller (firmware/) fed a fuzzed bus and sensors.
 *
 * The input is a script, a tick per 12 bytes: an 11-bit identifier, a length
 * and 8 payload bytes for a frame to the controller (any frame: NMT, SDO,
 * commands, garbage), then the ADC, the encoder's step and the inputs of the
 * tick's sample; an encoder step of 127 is a tick off the bus (bus-off: no
 * frame in or out). A HAL of its own (no CMocka) records what the controller
 * does, and after every tick the machine's rules must hold:
 *   - the drive is written once per tick, and off (zero speed) in FAULT and
 *     in any NMT state but operational;
 *   - a commanded speed is within the largest top speed the table allows;
 *   - every parameter is within its table's range, however the SDO writes
 *     went. */
#include <stdbool.h>             /* bool */
#include <stdint.h>              /* uint8_t */
#include <stdlib.h>              /* abort */
#include <string.h>              /* memset */
#include "firmware/controller.h" /* ctl_init, ctl_tick, ctl_view */
#include "firmware/params.h"     /* param_table, param_get */
#include "hal/hal.h"             /* the interface implemented here */
#include "proto/proto.h"         /* PROTO_STATE_FAULT, PROTO_HB_OPERATIONAL */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static struct {
    uint32_t ticks;
    hal_sample_t sample;
    struct can_frame rx;
    bool rx_full;
    uint32_t drive_writes;
    int32_t velocity;
    bool enable;
    bool bus_off;
} hal;

void hal_init(void) {}
uint32_t hal_ticks(void) { return hal.ticks; }
void hal_sample_read(hal_sample_t *s)
{
    *s = hal.sample;
    hal.sample.fresh = false;
}
void hal_drive_write(int32_t velocity_nm_per_s, bool enable)
{
    hal.drive_writes++;
    hal.velocity = velocity_nm_per_s;
    hal.enable = enable;
}
uint32_t hal_peer_silence_ticks(void) { return 0; }
bool hal_can_send(const struct can_frame *frame)
{
    (void)frame;
    return !hal.bus_off;
}
bool hal_can_bus_off(void) { return hal.bus_off; }
bool hal_can_receive(struct can_frame *frame)
{
    if (!hal.rx_full || hal.bus_off)
        return false;
    *frame = hal.rx;
    hal.rx_full = false;
    return true;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    memset(&hal, 0, sizeof hal);
    ctl_init();
    int32_t encoder = 0;
    for (size_t at = 0; at + 12 <= size && hal.ticks < 4000; at += 12) {
        const uint8_t *d = data + at;
        memset(&hal.rx, 0, sizeof hal.rx);
        hal.rx.can_id = (uint32_t)(d[0] | (d[1] & 0x07u) << 8);
        hal.rx.can_dlc = d[1] >> 4 <= 8 ? d[1] >> 4 : 8;
        memcpy(hal.rx.data, d + 2, 8);
        hal.rx_full = (d[1] & 0x08u) == 0; /* now and then a tick without a frame */
        encoder += (int8_t)d[10];
        hal.bus_off = d[10] == 0x7F;
        hal.sample = (hal_sample_t){ .adc_counts = (int32_t)((int8_t)d[11]) * 4096,
                                     .encoder_counts = encoder,
                                     .inputs = (uint8_t)(d[11] & 0x0Fu) == 0x0F ? 0x01 : 0,
                                     .seq = (uint8_t)(hal.ticks & 0x0Fu),
                                     .fresh = true };
        const uint32_t writes = hal.drive_writes;
        hal.ticks++;
        ctl_tick();
        const ctl_view_t *v = ctl_view();
        if (hal.drive_writes != writes + 1)
            abort(); /* one drive command per tick */
        const bool may_move = v->state != PROTO_STATE_FAULT && v->nmt_state == PROTO_HB_OPERATIONAL;
        if (!may_move && (hal.enable && hal.velocity != 0))
            abort(); /* moving in FAULT or outside NMT operational */
        /* the largest top speed the table allows: the one in use may be lower */
        const int64_t vmax_nm_per_s = (int64_t)param_table[PARAM_MAX_SPEED_UM_PER_MIN].max * 1000 / 60 + 1;
        if (hal.enable && (hal.velocity > vmax_nm_per_s || hal.velocity < -vmax_nm_per_s))
            abort(); /* beyond any top speed */
        for (int p = 0; p < PARAM_COUNT; p++) {
            const int32_t x = param_get((param_id_t)p);
            if (x < param_table[p].min || x > param_table[p].max)
                abort(); /* a parameter out of its range */
        }
    }
    return 0;
}

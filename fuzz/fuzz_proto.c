/* fuzz_proto.c - every decoder of the message table (proto/proto.c) on any frame.
 *
 * The first two bytes are the identifier (11 bits, and the flag bits from the
 * top of the second), the third the length, the rest the payload. Each
 * decoder must refuse what is not its message, and a message it takes must
 * come back the same from its encoder: decode, encode, compare the bytes. */
#include <stdint.h>        /* uint8_t */
#include <stdlib.h>        /* abort */
#include <string.h>        /* memcmp, memset */
#include "proto/proto.h"   /* every proto_decode_*, proto_encode_* */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void same(const struct can_frame *a, const struct can_frame *b)
{
    if (a->can_id != b->can_id || a->can_dlc != b->can_dlc || memcmp(a->data, b->data, a->can_dlc) != 0)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 3)
        return 0;
    struct can_frame f, g;
    memset(&f, 0, sizeof f);
    f.can_id = (uint32_t)(data[0] | (data[1] & 0x07u) << 8);
    if (data[1] & 0x80u) /* now and then a flag the decoders must refuse */
        f.can_id |= (data[1] & 0x40u) ? CAN_RTR_FLAG : CAN_EFF_FLAG;
    f.can_dlc = data[2] % 9u;
    memcpy(f.data, data + 3, size - 3 < 8 ? size - 3 : 8);
    proto_nmt_t nmt;
    proto_sync_t sync;
    proto_heartbeat_t hb;
    proto_emcy_t emcy;
    proto_status_t st;
    proto_telem_force_t tf;
    proto_telem_motion_t tm;
    proto_result_t res;
    proto_sensor_t sen;
    proto_host_cmd_t hc;
    proto_drive_cmd_t dc;
    proto_sdo_t sdo;
    if (proto_decode_nmt(&f, &nmt) == PROTO_OK) {
        proto_encode_nmt(&g, &nmt);
        same(&f, &g);
    }
    if (proto_decode_sync(&f, &sync) == PROTO_OK) {
        proto_encode_sync(&g, &sync);
        same(&f, &g);
    }
    for (uint8_t node = 0; node < 4; node++) {
        if (proto_decode_heartbeat(&f, node, &hb) == PROTO_OK) {
            proto_encode_heartbeat(&g, node, &hb);
            same(&f, &g);
        }
        if (proto_decode_emcy(&f, node, &emcy) == PROTO_OK) {
            proto_encode_emcy(&g, node, &emcy);
            same(&f, &g);
        }
    }
    if (proto_decode_status(&f, &st) == PROTO_OK) {
        proto_encode_status(&g, &st);
        same(&f, &g);
    }
    if (proto_decode_telem_force(&f, &tf) == PROTO_OK) {
        proto_encode_telem_force(&g, &tf);
        same(&f, &g);
    }
    if (proto_decode_telem_motion(&f, &tm) == PROTO_OK) {
        proto_encode_telem_motion(&g, &tm);
        same(&f, &g);
    }
    if (proto_decode_result(&f, &res) == PROTO_OK) { /* the payload's unused bits may differ */
        proto_encode_result(&g, &res);
        proto_result_t back;
        if (proto_decode_result(&g, &back) != PROTO_OK || back.index != res.index || back.value != res.value ||
            back.method != res.method || back.quality != res.quality)
            abort();
    }
    if (proto_decode_sensor(&f, &sen) == PROTO_OK) {
        proto_encode_sensor(&g, &sen);
        same(&f, &g);
    }
    if (proto_decode_host_cmd(&f, &hc) == PROTO_OK) {
        proto_encode_host_cmd(&g, &hc);
        proto_host_cmd_t back;
        if (proto_decode_host_cmd(&g, &back) != PROTO_OK || back.command != hc.command || back.argument != hc.argument)
            abort();
    }
    if (proto_decode_drive_cmd(&f, &dc) == PROTO_OK) {
        proto_encode_drive_cmd(&g, &dc);
        proto_drive_cmd_t back;
        if (proto_decode_drive_cmd(&g, &back) != PROTO_OK || back.velocity_nm_per_s != dc.velocity_nm_per_s ||
            back.enable != dc.enable || back.seq != dc.seq)
            abort();
    }
    for (uint32_t id = 0x580; id <= 0x680; id += 0x80)
        if (proto_decode_sdo(&f, id + PROTO_NODE_CONTROLLER, &sdo) == PROTO_OK) {
            proto_encode_sdo(&g, id + PROTO_NODE_CONTROLLER, &sdo);
            same(&f, &g);
        }
    return 0;
}

/* sdo.c - expedited SDO server on the parameter table (see sdo.h). */
#include "sdo.h"
#include "proto/proto.h" /* proto_decode_sdo, proto_encode_sdo, PROTO_SDO_* */

#define SDO_CCS_DOWNLOAD_2 0x2BU /* expedited, size indicated, n = 2 unused bytes */
#define SDO_CCS_DOWNLOAD_1 0x2FU /* n = 3 */

void sdo_init(sdo_t *s)
{
    *s = (sdo_t){ 0 };
    s->last_written = PARAM_COUNT;
}

static sdo_result_t answer(struct can_frame *reply, uint8_t cs, uint16_t index, uint8_t sub, uint32_t data)
{
    proto_sdo_t m = { .command = cs, .index = index, .subindex = sub, .data = data };
    proto_encode_sdo(reply, PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER), &m);
    return SDO_REPLIED;
}

static sdo_result_t abort_with(sdo_t *s, struct can_frame *reply, const proto_sdo_t *req, uint32_t code)
{
    s->aborts++;
    s->last_abort = code;
    return answer(reply, PROTO_SDO_ABORT, req->index, req->subindex, code);
}

/* The value carried by an expedited download of `bytes` bytes. */
static int32_t download_value(uint32_t data, uint8_t bytes)
{
    if (bytes == 1)
        return (int8_t)(uint8_t)data;
    if (bytes == 2)
        return (int16_t)(uint16_t)data;
    return (int32_t)data;
}

static uint32_t abort_code(param_status_t st)
{
    switch (st) {
    case PARAM_E_LOW: return PROTO_SDO_ABORT_RANGE_LOW;
    case PARAM_E_HIGH: return PROTO_SDO_ABORT_RANGE_HIGH;
    case PARAM_E_BUSY: return PROTO_SDO_ABORT_STATE;
    default: return PROTO_SDO_ABORT_NO_OBJECT;
    }
}

sdo_result_t sdo_handle(sdo_t *s, const struct can_frame *req, bool test_running, struct can_frame *reply)
{
    proto_sdo_t m;
    if (proto_decode_sdo(req, PROTO_ID_SDO_RX(PROTO_NODE_CONTROLLER), &m) != PROTO_OK) {
        s->malformed++;
        return SDO_MALFORMED;
    }
    s->requests++;
    uint8_t bytes;
    switch (m.command) {
    case PROTO_SDO_ABORT:
        return SDO_NO_REPLY;
    case PROTO_SDO_CCS_UPLOAD:
        bytes = 0;
        break;
    case PROTO_SDO_CCS_DOWNLOAD: bytes = 4; break;
    case SDO_CCS_DOWNLOAD_2: bytes = 2; break;
    case SDO_CCS_DOWNLOAD_1: bytes = 1; break;
    default:
        return abort_with(s, reply, &m, PROTO_SDO_ABORT_CS);
    }
    param_id_t id = param_find_od(m.index);
    if (id == PARAM_COUNT)
        return abort_with(s, reply, &m, PROTO_SDO_ABORT_NO_OBJECT);
    if (m.subindex != 0)
        return abort_with(s, reply, &m, PROTO_SDO_ABORT_NO_SUB);
    if (bytes == 0) {
        s->uploads++;
        return answer(reply, PROTO_SDO_SCS_UPLOAD, m.index, 0, (uint32_t)param_get(id));
    }
    param_status_t st = param_set(id, download_value(m.data, bytes), test_running);
    if (st != PARAM_OK)
        return abort_with(s, reply, &m, abort_code(st));
    s->downloads++;
    s->last_written = id;
    answer(reply, PROTO_SDO_SCS_DOWNLOAD, m.index, 0, 0);
    return SDO_WRITTEN;
}

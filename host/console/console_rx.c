/* console_rx.c - a frame decoded into what it tells a host node (see console_rx.h). */
#include "console_rx.h"

proto_err_t console_rx_decode(const struct can_frame *f, console_rx_t *rx)
{
    proto_err_t err = PROTO_OK;
    rx->kind = CONSOLE_RX_NONE;
    rx->node = 0;
    console_rx_kind_t kind = CONSOLE_RX_NONE;
    switch (f->can_id) {
    case PROTO_ID_SYNC:
        kind = CONSOLE_RX_SYNC;
        break;
    case PROTO_ID_HEARTBEAT(PROTO_NODE_CONTROLLER):
        kind = CONSOLE_RX_HEARTBEAT;
        err = proto_decode_heartbeat(f, PROTO_NODE_CONTROLLER, &rx->m.heartbeat);
        break;
    case PROTO_ID_SDO_TX(PROTO_NODE_CONTROLLER):
        kind = CONSOLE_RX_SDO;
        err = proto_decode_sdo(f, f->can_id, &rx->m.sdo);
        break;
    case PROTO_ID_STATUS:
        kind = CONSOLE_RX_STATUS;
        err = proto_decode_status(f, &rx->m.status);
        break;
    case PROTO_ID_TELEM_FORCE:
        kind = CONSOLE_RX_TELEM_FORCE;
        err = proto_decode_telem_force(f, &rx->m.force);
        break;
    case PROTO_ID_TELEM_MOTION:
        kind = CONSOLE_RX_TELEM_MOTION;
        err = proto_decode_telem_motion(f, &rx->m.motion);
        break;
    case PROTO_ID_RESULT:
        kind = CONSOLE_RX_RESULT;
        err = proto_decode_result(f, &rx->m.result);
        break;
    case PROTO_ID_EMCY(PROTO_NODE_CONTROLLER):
    case PROTO_ID_EMCY(PROTO_NODE_PLANT):
        kind = CONSOLE_RX_EMCY;
        rx->node = (uint8_t)(f->can_id - PROTO_ID_EMCY(0));
        err = proto_decode_emcy(f, rx->node, &rx->m.emcy);
        break;
    default:
        break;
    }
    if (err == PROTO_OK)
        rx->kind = kind;
    return err;
}

/* nmt.c - NMT slave and heartbeat producer (see nmt.h). */
#include "nmt.h"
#include "proto/proto.h" /* proto_decode_nmt, proto_encode_heartbeat, PROTO_NMT_*, PROTO_HB_* */

static void heartbeat(struct can_frame *f, uint8_t state)
{
    proto_heartbeat_t hb = { .state = state };
    proto_encode_heartbeat(f, PROTO_NODE_CONTROLLER, &hb);
}

void nmt_init(nmt_t *n, uint32_t now, struct can_frame *bootup)
{
    *n = (nmt_t){ 0 };
    heartbeat(bootup, PROTO_HB_BOOTUP);
    n->state = PROTO_HB_OPERATIONAL; /* self-starting */
    n->next_hb_tick = now + NMT_HEARTBEAT_TICKS;
}

nmt_action_t nmt_handle(nmt_t *n, const struct can_frame *f)
{
    proto_nmt_t m;
    if (proto_decode_nmt(f, &m) != PROTO_OK) {
        n->malformed++;
        return NMT_MALFORMED;
    }
    if (m.node != 0 && m.node != PROTO_NODE_CONTROLLER)
        return NMT_NOT_FOR_US;
    n->commands++;
    uint8_t before = n->state;
    switch (m.command) {
    case PROTO_NMT_START: n->state = PROTO_HB_OPERATIONAL; break;
    case PROTO_NMT_STOP: n->state = PROTO_HB_STOPPED; break;
    case PROTO_NMT_PREOPERATIONAL: n->state = PROTO_HB_PREOPERATIONAL; break;
    case PROTO_NMT_RESET_NODE: return NMT_RESET_NODE;
    default: return NMT_RESET_COMM; /* the decoder let only RESET_COMM through here */
    }
    return n->state != before ? NMT_STATE_CHANGED : NMT_NONE;
}

bool nmt_tick(nmt_t *n, uint32_t now, struct can_frame *hb)
{
    /* signed difference: correct across the wrap of the tick counter */
    if ((int32_t)(now - n->next_hb_tick) < 0)
        return false;
    n->next_hb_tick = now + NMT_HEARTBEAT_TICKS;
    heartbeat(hb, n->state);
    return true;
}

bool nmt_operational(const nmt_t *n)
{
    return n->state == PROTO_HB_OPERATIONAL;
}

bool nmt_sdo_allowed(const nmt_t *n)
{
    return n->state == PROTO_HB_OPERATIONAL || n->state == PROTO_HB_PREOPERATIONAL;
}

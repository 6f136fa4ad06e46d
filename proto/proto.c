/* proto.c - the message table's layout and the table-driven codec (see proto.h). */
#include "proto.h"
#include "proto.def" /* PROTO_MESSAGES, PROTO_SIGNALS_* */
#include <stddef.h>  /* NULL */

#define N_(a) (uint8_t)(sizeof(a) / sizeof((a)[0]))

/* ---- the table (proto.def): the layout only, the text is the host's ------- */
#define LAYOUT(name, start, length, is_signed, mux, factor, unit) { start, length, is_signed, mux },
#define SIGNAL_LIST(sym) static const proto_signal_t sig_##sym[] = { PROTO_SIGNALS_##sym(LAYOUT) };
PROTO_SIGNAL_LISTS(SIGNAL_LIST)
#undef SIGNAL_LIST
#undef LAYOUT

#define RESULT_FIRST_VALUE 3 /* index of PeakForce in sig_result */
_Static_assert(N_(sig_result) == RESULT_FIRST_VALUE + PROTO_RES_COUNT + 2, "one value signal per result index");
_Static_assert(PROTO_RES_COUNT <= 32 && PROTO_METHOD_COUNT <= 32, "ResultIndex and Method have 5 bits");

#define MESSAGE(id, name, dlc, sender, sym) { id, dlc, N_(sig_##sym), sig_##sym },
const proto_message_t proto_messages[] = { PROTO_MESSAGES(MESSAGE) };
#undef MESSAGE
const uint32_t proto_message_count = sizeof proto_messages / sizeof proto_messages[0];

const proto_message_t *proto_message_find(uint32_t id)
{
    for (uint32_t i = 0; i < proto_message_count; i++)
        if (proto_messages[i].id == id)
            return &proto_messages[i];
    return NULL;
}

/* ---- table-driven packing --------------------------------------------------- */
static int32_t mux_value(const proto_message_t *msg, const int32_t *raw)
{
    for (uint8_t i = 0; i < msg->signal_count; i++)
        if (msg->signals[i].mux == PROTO_MUX_SWITCH)
            return raw[i];
    return PROTO_MUX_NONE;
}

/* Plain signals, the multiplexor and PROTO_MUX_OBJECT's raw value always;
 * a multiplexed one for its value only. */
static bool signal_present(const proto_signal_t *s, int32_t mux)
{
    return s->mux < 0 || s->mux == mux;
}

/* The payload is kept as two 32-bit halves (lo: bytes 0..3, hi: 4..7): a
 * 32-bit MCU shifts a 64-bit value in several instructions and a call, and
 * every signal is at most 32 bits of raw value. Same bits as one uint64. */

/* The low `length` bits of v (all of them from 32 on). */
static uint32_t low_bits(uint32_t v, uint8_t length)
{
    return length >= 32 ? v : v & ((1U << length) - 1U);
}

/* The bits of a half's first n bytes (n >= 4: all). */
static uint32_t byte_mask(uint32_t n)
{
    return n >= 4 ? ~0U : (1U << (8U * n)) - 1U;
}

void proto_pack(const proto_message_t *msg, const int32_t *raw, struct can_frame *f)
{
    uint32_t lo = 0, hi = 0;
    int32_t mux = mux_value(msg, raw);
    for (uint8_t i = 0; i < msg->signal_count; i++) {
        const proto_signal_t *s = &msg->signals[i];
        if (!signal_present(s, mux))
            continue;
        uint32_t v = low_bits((uint32_t)raw[i], s->length);
        if (s->start_bit >= 32) {
            hi |= v << (s->start_bit - 32U); /* bits beyond 64 are dropped */
        } else {
            lo |= v << s->start_bit;
            if (s->start_bit > 0)
                hi |= v >> (32U - s->start_bit);
        }
    }
    /* the bytes past the dlc are zero: masked, then all eight stored in a
     * row (no loop, no memset: the frame has no padding) */
    lo &= byte_mask(msg->dlc);
    hi &= byte_mask(msg->dlc > 4 ? msg->dlc - 4U : 0U);
    *f = (struct can_frame){ .can_id = msg->id, .can_dlc = msg->dlc };
    f->data[0] = (uint8_t)lo;
    f->data[1] = (uint8_t)(lo >> 8);
    f->data[2] = (uint8_t)(lo >> 16);
    f->data[3] = (uint8_t)(lo >> 24);
    f->data[4] = (uint8_t)hi;
    f->data[5] = (uint8_t)(hi >> 8);
    f->data[6] = (uint8_t)(hi >> 16);
    f->data[7] = (uint8_t)(hi >> 24);
}

void proto_unpack(const proto_message_t *msg, const struct can_frame *f, int32_t *raw)
{
    /* the bytes past the dlc are not the message's */
    uint32_t lo = ((uint32_t)f->data[0] | (uint32_t)f->data[1] << 8 | (uint32_t)f->data[2] << 16 |
                   (uint32_t)f->data[3] << 24) & byte_mask(f->can_dlc);
    uint32_t hi = ((uint32_t)f->data[4] | (uint32_t)f->data[5] << 8 | (uint32_t)f->data[6] << 16 |
                   (uint32_t)f->data[7] << 24) & byte_mask(f->can_dlc > 4 ? f->can_dlc - 4U : 0U);
    /* The multiplexor is unpacked first so that the other signals know it. */
    int32_t mux = PROTO_MUX_NONE;
    for (int pass = 0; pass < 2; pass++) {
        for (uint8_t i = 0; i < msg->signal_count; i++) {
            const proto_signal_t *s = &msg->signals[i];
            bool is_switch = s->mux == PROTO_MUX_SWITCH;
            if ((pass == 0) != is_switch)
                continue;
            if (!signal_present(s, mux)) {
                raw[i] = 0;
                continue;
            }
            uint32_t at = s->start_bit >= 32 ? hi >> (s->start_bit - 32U)
                          : s->start_bit == 0 ? lo
                                              : (lo >> s->start_bit) | (hi << (32U - s->start_bit));
            uint32_t bits = low_bits(at, s->length);
            if (s->is_signed && s->length < 32 && (bits & (1U << (s->length - 1U))))
                bits |= ~((1U << s->length) - 1U); /* sign-extend */
            raw[i] = (int32_t)bits;
            if (is_switch)
                mux = raw[i];
        }
    }
}

/* Common checks of every decoder: a plain classical data frame of this id and
 * exactly the table's length. */
static proto_err_t check_frame(const struct can_frame *f, uint32_t id, uint8_t dlc)
{
    if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))
        return PROTO_E_FLAGS;
    if (f->can_id != id)
        return PROTO_E_ID;
    if (f->can_dlc != dlc)
        return PROTO_E_DLC;
    return PROTO_OK;
}

/* Decode steps shared by every message: find, check, unpack. The message must
 * have the layout the decoder reads: an id computed from a node (EMCY of node
 * 0 is SYNC's id, 0x080) or given by the caller (SDO) is another message's
 * otherwise, with fewer signals than the decoder reads back. */
static proto_err_t unpack_checked(const struct can_frame *f, uint32_t id, const proto_signal_t *layout,
                                  int32_t *raw)
{
    const proto_message_t *msg = proto_message_find(id);
    if (msg == NULL || msg->signals != layout)
        return PROTO_E_ID;
    proto_err_t err = check_frame(f, id, msg->dlc);
    if (err != PROTO_OK)
        return err;
    proto_unpack(msg, f, raw);
    return PROTO_OK;
}

static void pack_id(uint32_t id, const int32_t *raw, struct can_frame *f)
{
    proto_pack(proto_message_find(id), raw, f);
}

/* ---- typed encoders and decoders ------------------------------------------- */
void proto_encode_nmt(struct can_frame *f, const proto_nmt_t *m)
{
    int32_t raw[] = { m->command, m->node };
    pack_id(PROTO_ID_NMT, raw, f);
}

proto_err_t proto_decode_nmt(const struct can_frame *f, proto_nmt_t *m)
{
    int32_t raw[2];
    proto_err_t err = unpack_checked(f, PROTO_ID_NMT, sig_nmt, raw);
    if (err != PROTO_OK)
        return err;
    switch (raw[0]) {
    case PROTO_NMT_START: case PROTO_NMT_STOP: case PROTO_NMT_PREOPERATIONAL:
    case PROTO_NMT_RESET_NODE: case PROTO_NMT_RESET_COMM:
        break;
    default:
        return PROTO_E_VALUE;
    }
    m->command = (uint8_t)raw[0];
    m->node = (uint8_t)raw[1];
    return PROTO_OK;
}

void proto_encode_sync(struct can_frame *f, const proto_sync_t *m)
{
    int32_t raw[] = { m->counter };
    pack_id(PROTO_ID_SYNC, raw, f);
}

proto_err_t proto_decode_sync(const struct can_frame *f, proto_sync_t *m)
{
    int32_t raw[1];
    proto_err_t err = unpack_checked(f, PROTO_ID_SYNC, sig_sync, raw);
    if (err != PROTO_OK)
        return err;
    if (raw[0] < 1 || raw[0] > (int32_t)PROTO_SYNC_COUNTER_MAX)
        return PROTO_E_VALUE;
    m->counter = (uint8_t)raw[0];
    return PROTO_OK;
}

/* Every node's heartbeat has one layout; the table lists the project's nodes
 * (a host on another node id, HOST_NODE_ID, uses the same): the layout of
 * the table's, the id of the node. */
static const proto_message_t *heartbeat_layout(void)
{
    return proto_message_find(PROTO_ID_HEARTBEAT(PROTO_NODE_HOST));
}

void proto_encode_heartbeat(struct can_frame *f, uint8_t node, const proto_heartbeat_t *m)
{
    int32_t raw[] = { m->state };
    proto_pack(heartbeat_layout(), raw, f);
    f->can_id = PROTO_ID_HEARTBEAT(node & 0x7FU);
}

proto_err_t proto_decode_heartbeat(const struct can_frame *f, uint8_t node, proto_heartbeat_t *m)
{
    int32_t raw[1];
    const proto_message_t *msg = heartbeat_layout();
    proto_err_t err = check_frame(f, PROTO_ID_HEARTBEAT(node & 0x7FU), msg->dlc);
    if (err != PROTO_OK)
        return err;
    proto_unpack(msg, f, raw);
    switch (raw[0]) {
    case PROTO_HB_BOOTUP: case PROTO_HB_STOPPED: case PROTO_HB_OPERATIONAL:
    case PROTO_HB_PREOPERATIONAL:
        break;
    default:
        return PROTO_E_VALUE;
    }
    m->state = (uint8_t)raw[0];
    return PROTO_OK;
}

void proto_encode_emcy(struct can_frame *f, uint8_t node, const proto_emcy_t *m)
{
    int32_t raw[] = { m->code, m->error_register, m->state, m->value };
    pack_id(PROTO_ID_EMCY(node), raw, f);
}

proto_err_t proto_decode_emcy(const struct can_frame *f, uint8_t node, proto_emcy_t *m)
{
    int32_t raw[4];
    proto_err_t err = unpack_checked(f, PROTO_ID_EMCY(node), sig_emcy, raw);
    if (err != PROTO_OK)
        return err;
    m->code = (uint16_t)raw[0];
    m->error_register = (uint8_t)raw[1];
    m->state = (uint8_t)raw[2];
    m->value = raw[3];
    return PROTO_OK;
}

void proto_encode_status(struct can_frame *f, const proto_status_t *m)
{
    int32_t raw[] = { m->state, m->flags, m->fault_code, (int32_t)m->tick };
    pack_id(PROTO_ID_STATUS, raw, f);
}

proto_err_t proto_decode_status(const struct can_frame *f, proto_status_t *m)
{
    int32_t raw[4];
    proto_err_t err = unpack_checked(f, PROTO_ID_STATUS, sig_status, raw);
    if (err != PROTO_OK)
        return err;
    if (raw[0] > PROTO_STATE_FAULT)
        return PROTO_E_VALUE;
    m->state = (uint8_t)raw[0];
    m->flags = (uint8_t)raw[1];
    m->fault_code = (uint16_t)raw[2];
    m->tick = (uint32_t)raw[3];
    return PROTO_OK;
}

void proto_encode_telem_force(struct can_frame *f, const proto_telem_force_t *m)
{
    int32_t raw[] = { m->force_mN, m->time_ms, m->seq, m->state };
    pack_id(PROTO_ID_TELEM_FORCE, raw, f);
}

proto_err_t proto_decode_telem_force(const struct can_frame *f, proto_telem_force_t *m)
{
    int32_t raw[4];
    proto_err_t err = unpack_checked(f, PROTO_ID_TELEM_FORCE, sig_telem_force, raw);
    if (err != PROTO_OK)
        return err;
    if (raw[3] > PROTO_STATE_FAULT)
        return PROTO_E_VALUE;
    m->force_mN = raw[0];
    m->time_ms = (uint16_t)raw[1];
    m->seq = (uint8_t)raw[2];
    m->state = (uint8_t)raw[3];
    return PROTO_OK;
}

void proto_encode_telem_motion(struct can_frame *f, const proto_telem_motion_t *m)
{
    int32_t raw[] = { m->position_nm, m->extension_nm };
    pack_id(PROTO_ID_TELEM_MOTION, raw, f);
}

proto_err_t proto_decode_telem_motion(const struct can_frame *f, proto_telem_motion_t *m)
{
    int32_t raw[2];
    proto_err_t err = unpack_checked(f, PROTO_ID_TELEM_MOTION, sig_telem_motion, raw);
    if (err != PROTO_OK)
        return err;
    m->position_nm = raw[0];
    m->extension_nm = raw[1];
    return PROTO_OK;
}

void proto_encode_result(struct can_frame *f, const proto_result_t *m)
{
    int32_t raw[N_(sig_result)];
    raw[0] = m->index;
    raw[1] = m->method;
    raw[2] = m->quality;
    for (uint8_t i = RESULT_FIRST_VALUE; i < RESULT_FIRST_VALUE + PROTO_RES_COUNT; i++)
        raw[i] = m->value; /* only the slot of this index is packed */
    raw[RESULT_FIRST_VALUE + PROTO_RES_COUNT] = m->total;
    raw[RESULT_FIRST_VALUE + PROTO_RES_COUNT + 1] = m->set_seq;
    pack_id(PROTO_ID_RESULT, raw, f);
}

proto_err_t proto_decode_result(const struct can_frame *f, proto_result_t *m)
{
    int32_t raw[N_(sig_result)];
    proto_err_t err = unpack_checked(f, PROTO_ID_RESULT, sig_result, raw);
    if (err != PROTO_OK)
        return err;
    if (raw[0] >= PROTO_RES_COUNT || raw[1] >= PROTO_METHOD_COUNT)
        return PROTO_E_VALUE;
    m->index = (uint8_t)raw[0];
    m->method = (uint8_t)raw[1];
    m->quality = (uint8_t)raw[2];
    m->value = raw[RESULT_FIRST_VALUE + m->index];
    m->total = (uint8_t)raw[RESULT_FIRST_VALUE + PROTO_RES_COUNT];
    m->set_seq = (uint8_t)raw[RESULT_FIRST_VALUE + PROTO_RES_COUNT + 1];
    return PROTO_OK;
}

void proto_encode_sensor(struct can_frame *f, const proto_sensor_t *m)
{
    int32_t raw[] = { m->encoder_counts, m->adc_counts, m->inputs, m->seq };
    pack_id(PROTO_ID_SENSOR, raw, f);
}

proto_err_t proto_decode_sensor(const struct can_frame *f, proto_sensor_t *m)
{
    int32_t raw[4];
    proto_err_t err = unpack_checked(f, PROTO_ID_SENSOR, sig_sensor, raw);
    if (err != PROTO_OK)
        return err;
    m->encoder_counts = raw[0];
    m->adc_counts = raw[1];
    m->inputs = (uint8_t)raw[2];
    m->seq = (uint8_t)raw[3];
    return PROTO_OK;
}

void proto_encode_host_cmd(struct can_frame *f, const proto_host_cmd_t *m)
{
    int32_t raw[] = { m->command, m->source, m->argument };
    pack_id(PROTO_ID_HOST_CMD, raw, f);
}

proto_err_t proto_decode_host_cmd(const struct can_frame *f, proto_host_cmd_t *m)
{
    int32_t raw[3];
    proto_err_t err = unpack_checked(f, PROTO_ID_HOST_CMD, sig_host_cmd, raw);
    if (err != PROTO_OK)
        return err;
    if (raw[0] < PROTO_CMD_START || raw[0] > PROTO_CMD_CLEAR_FAULT)
        return PROTO_E_VALUE;
    m->command = (uint8_t)raw[0];
    m->source = (uint8_t)raw[1];
    m->argument = raw[2];
    return PROTO_OK;
}

void proto_encode_drive_cmd(struct can_frame *f, const proto_drive_cmd_t *m)
{
    int32_t raw[] = { m->velocity_nm_per_s, m->enable ? 1 : 0, m->seq };
    pack_id(PROTO_ID_DRIVE_CMD, raw, f);
}

proto_err_t proto_decode_drive_cmd(const struct can_frame *f, proto_drive_cmd_t *m)
{
    int32_t raw[3];
    proto_err_t err = unpack_checked(f, PROTO_ID_DRIVE_CMD, sig_drive_cmd, raw);
    if (err != PROTO_OK)
        return err;
    m->velocity_nm_per_s = raw[0];
    m->enable = raw[1] != 0;
    m->seq = (uint8_t)raw[2];
    return PROTO_OK;
}

void proto_encode_sdo(struct can_frame *f, uint32_t cob_id, const proto_sdo_t *m)
{
    int32_t raw[] = { m->command, m->index, m->subindex, (int32_t)m->data };
    pack_id(cob_id, raw, f);
}

proto_err_t proto_decode_sdo(const struct can_frame *f, uint32_t cob_id, proto_sdo_t *m)
{
    int32_t raw[4];
    proto_err_t err = unpack_checked(f, cob_id, sig_sdo, raw);
    if (err != PROTO_OK)
        return err;
    m->command = (uint8_t)raw[0];
    m->index = (uint16_t)raw[1];
    m->subindex = (uint8_t)raw[2];
    m->data = (uint32_t)raw[3];
    return PROTO_OK;
}

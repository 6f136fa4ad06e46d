/* proto_text.h - the host's side of the message table: names, scale factors, units.
 *
 * Expanded from the same proto.def as the codec, so the two cannot drift;
 * linked into the host and the tests only, never into the firmware image (the
 * controller needs the bits, not the words). Indexed as proto_messages[]. */
#ifndef PROTO_TEXT_H
#define PROTO_TEXT_H

#include <stdint.h> /* uint8_t, uint16_t */
#include "proto.h"  /* proto_message_t */

typedef struct {
    const char *name;        /* DBC signal name */
    const char *factor_text; /* physical = raw * factor, as the DBC writes it */
    double factor;           /* the same number */
    const char *unit;
} proto_signal_text_t;

typedef struct {
    const char *name;   /* DBC message name */
    const char *sender; /* DBC node name */
    const proto_signal_text_t *signals; /* as msg->signals */
} proto_message_text_t;

/* The text of a message of proto_messages[] (NULL for any other pointer), and
 * of its signal i. */
const proto_message_text_t *proto_message_text(const proto_message_t *msg);
const proto_signal_text_t *proto_signal_text(const proto_message_t *msg, uint8_t i);

/* Name of an EMCY code (a refused command's too: "refused_no_plant"), of a
 * state, of a result, of a method; "unknown" when none. */
const char *proto_emcy_name(uint16_t code);
const char *proto_state_name(uint8_t state);
const char *proto_result_name(uint8_t index);
const char *proto_method_name(uint8_t method);
/* Name of a HOST_CMD command ("start"), as the DBC's value table has it. */
const char *proto_cmd_name(uint8_t command);
/* Why a command was refused (proto_refusal_t), in words. */
const char *proto_refusal_text(uint8_t reason);

#endif /* PROTO_TEXT_H */

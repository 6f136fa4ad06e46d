/* proto_text.c - the message table's text, for the host (see proto_text.h). */
#include "proto_text.h"
#include <stddef.h>  /* NULL */
#include "proto.def" /* PROTO_MESSAGES, PROTO_SIGNALS_* */

#define N_(a) (uint8_t)(sizeof(a) / sizeof((a)[0]))

#define TEXT(name, start, length, is_signed, mux, factor, unit) { #name, #factor, factor, unit },
#define SIGNAL_LIST(sym) static const proto_signal_text_t txt_##sym[] = { PROTO_SIGNALS_##sym(TEXT) };
PROTO_SIGNAL_LISTS(SIGNAL_LIST)
#undef SIGNAL_LIST
#undef TEXT

#define MESSAGE(id, name, dlc, sender, sym) { #name, #sender, txt_##sym },
static const proto_message_text_t message_text[] = { PROTO_MESSAGES(MESSAGE) };
#undef MESSAGE

const proto_message_text_t *proto_message_text(const proto_message_t *msg)
{
    if (msg < proto_messages || msg >= proto_messages + proto_message_count)
        return NULL;
    return &message_text[msg - proto_messages];
}

const proto_signal_text_t *proto_signal_text(const proto_message_t *msg, uint8_t i)
{
    const proto_message_text_t *t = proto_message_text(msg);
    return t != NULL && i < msg->signal_count ? &t->signals[i] : NULL;
}

/* ---- names ---------------------------------------------------------------- */
const char *proto_emcy_name(uint16_t code)
{
    switch (code) {
    case PROTO_EMCY_NO_ERROR: return "no_error";
    case PROTO_EMCY_DRIVE_FAULT: return "drive_fault";
    case PROTO_EMCY_SENSOR_LOST: return "sensor_lost";
    case PROTO_EMCY_ENCODER: return "encoder_jump";
    case PROTO_EMCY_SENSOR_RANGE: return "sensor_range";
    case PROTO_EMCY_HEARTBEAT: return "heartbeat_lost";
    case PROTO_EMCY_BUS_OFF: return "bus_off";
    case PROTO_EMCY_PROTOCOL: return "protocol_error";
    case PROTO_EMCY_STALL: return "stall";
    case PROTO_EMCY_TRAVEL_LIMIT: return "travel_limit";
    case PROTO_EMCY_OVERLOAD: return "overload";
    case PROTO_EMCY_ESTOP: return "estop";
    case PROTO_EMCY_HOST_LOST: return "host_lost";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_STATE): return "refused_state";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_NO_PLANT): return "refused_no_plant";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_CALIBRATION): return "refused_calibration";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_NOT_OPERATIONAL): return "refused_not_operational";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_LIMIT): return "refused_limit";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_VALUE): return "refused_value";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_FAULT_PRESENT): return "refused_fault_present";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_METHOD): return "refused_method";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_NO_RESULTS): return "refused_no_results";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_MOVING): return "refused_moving";
    case PROTO_EMCY_REFUSED(PROTO_REFUSED_NOT_AUTHORIZED): return "refused_not_authorized";
    default: return "unknown";
    }
}

const char *proto_refusal_text(uint8_t reason)
{
    switch (reason) {
    case PROTO_REFUSED_STATE: return "the command does not fit the controller's state";
    case PROTO_REFUSED_NO_PLANT: return "the controller does not see its plant (no heartbeat or sensor samples)";
    case PROTO_REFUSED_CALIBRATION: return "the load-cell calibration is unusable";
    case PROTO_REFUSED_NOT_OPERATIONAL: return "the controller is not NMT operational";
    case PROTO_REFUSED_LIMIT: return "the motion would go into an active travel limit";
    case PROTO_REFUSED_VALUE: return "the argument is out of range";
    case PROTO_REFUSED_FAULT_PRESENT: return "a fault cause is still present";
    case PROTO_REFUSED_METHOD: return "the test method's windows are crossed (lower >= upper)";
    case PROTO_REFUSED_NO_RESULTS: return "there is no result set";
    case PROTO_REFUSED_MOVING: return "the crosshead is still moving (a tare needs it at rest)";
    case PROTO_REFUSED_NOT_AUTHORIZED: return "the command came from a node other than the controller's host (HOST_NODE_ID)";
    default: return "unknown reason";
    }
}

const char *proto_cmd_name(uint8_t command)
{
    static const char *const names[] = { "none", "start", "stop", "return", "tare", "jog", "results", "clear_fault" };
    return command < N_(names) ? names[command] : "unknown";
}

const char *proto_state_name(uint8_t state)
{
    static const char *const names[] = { "init", "idle", "tare", "preload", "pull",
                                         "broken", "return", "jog", "hold", "fault" };
    return state < N_(names) ? names[state] : "unknown";
}

const char *proto_result_name(uint8_t index)
{
    static const char *const names[PROTO_RES_COUNT] = {
        "peak_force", "tensile_strength", "modulus", "yield_stress", "strain_at_yield",
        "strain_at_break", "elongation_at_break", "elongation_at_peak", "position_at_peak",
        "force_at_break", "toe_offset", "test_time", "modulus_chord", "modulus_regression",
        "modulus_auto_segment", "modulus_force_window", "elongation_at_yield", "force_at_yield",
    };
    return index < PROTO_RES_COUNT ? names[index] : "unknown";
}

const char *proto_method_name(uint8_t method)
{
    static const char *const names[] = {
        "none", "maximum", "peak_over_area", "chord", "regression", "auto_segment",
        "force_window", "local_maximum", "offset", "break_drop", "break_sharp",
        "at_break", "toe", "clock",
    };
    return method < N_(names) ? names[method] : "unknown";
}

/* proto.h - the machine's CAN messages: one table, one codec, used by firmware, hal and host.
 *
 * The bottom floor of the house: it includes nothing of the project but the
 * frame type beside it. The table itself is proto.def; this codec carries only
 * its layout, and the text of it (names, scale factors, units) is the host's,
 * in proto_text.h, so that none of it is in the firmware image.
 *
 * Layout follows CANopen's predefined connection set (CiA 301): NMT 0x000,
 * SYNC 0x080, EMCY 0x080+node, TPDOn 0x080+n*0x100+node, RPDOn 0x100+n*0x100+node,
 * SDO 0x580/0x600+node, heartbeat 0x700+node. Every signal is little-endian
 * (Intel) and byte- or nibble-aligned, except RESULT's first two bytes, which
 * pack index, method and quality (5 + 5 + 6 bits). docs/tensile.dbc describes the same table
 * for outside tools; tests/unit/proto/test_dbc.c keeps the two in step.
 *
 * Decoders take a frame (bytes + dlc) and return an error instead of trusting it. */
#ifndef PROTO_H
#define PROTO_H

#include <stdbool.h>   /* bool */
#include <stdint.h>    /* int32_t, uint8_t, ... */
#include "can_frame.h" /* struct can_frame */

/* ---- nodes ---------------------------------------------------------------- */
#define PROTO_NODE_CONTROLLER 0x01U /* the firmware */
#define PROTO_NODE_PLANT 0x02U      /* drive, sensors and specimen */
#define PROTO_NODE_HOST 0x03U       /* operator console */

/* ---- COB-IDs -------------------------------------------------------------- */
#define PROTO_ID_NMT 0x000U
#define PROTO_ID_SYNC 0x080U
#define PROTO_ID_EMCY(node) (0x080U + (node))
#define PROTO_ID_STATUS 0x181U       /* controller TPDO1 */
#define PROTO_ID_TELEM_FORCE 0x281U  /* controller TPDO2 */
#define PROTO_ID_TELEM_MOTION 0x381U /* controller TPDO3 */
#define PROTO_ID_RESULT 0x481U       /* controller TPDO4 */
#define PROTO_ID_SENSOR 0x182U       /* plant TPDO1 */
#define PROTO_ID_HOST_CMD 0x201U     /* controller RPDO1 */
#define PROTO_ID_DRIVE_CMD 0x202U    /* plant RPDO1 */
#define PROTO_ID_SDO_TX(node) (0x580U + (node)) /* server -> client */
#define PROTO_ID_SDO_RX(node) (0x600U + (node)) /* client -> server */
#define PROTO_ID_HEARTBEAT(node) (0x700U + (node))

/* CiA 301: the SYNC counter runs 1..overflow; 240 is the largest allowed. */
#define PROTO_SYNC_COUNTER_MAX 240U

/* ---- enumerations carried on the bus ---------------------------------------- */
typedef enum { /* NMT command specifiers (CiA 301) */
    PROTO_NMT_START = 0x01,
    PROTO_NMT_STOP = 0x02,
    PROTO_NMT_PREOPERATIONAL = 0x80,
    PROTO_NMT_RESET_NODE = 0x81,
    PROTO_NMT_RESET_COMM = 0x82,
} proto_nmt_cmd_t;

typedef enum { /* heartbeat states (CiA 301) */
    PROTO_HB_BOOTUP = 0,
    PROTO_HB_STOPPED = 4,
    PROTO_HB_OPERATIONAL = 5,
    PROTO_HB_PREOPERATIONAL = 127,
} proto_hb_state_t;

typedef enum { /* controller test state (STATUS.state, TELEM_FORCE.state) */
    PROTO_STATE_INIT = 0,
    PROTO_STATE_IDLE = 1,
    PROTO_STATE_TARE = 2,    /* averaging the unloaded force */
    PROTO_STATE_PRELOAD = 3, /* moving until the preload force */
    PROTO_STATE_PULL = 4,    /* constant test speed, break detection armed */
    PROTO_STATE_BROKEN = 5,  /* break seen: crosshead stopping, results final */
    PROTO_STATE_RETURN = 6,  /* moving back to the start position */
    PROTO_STATE_JOG = 7,
    PROTO_STATE_HOLD = 8,    /* stopped by the operator */
    PROTO_STATE_FAULT = 9,   /* motor off until the fault is cleared */
} proto_state_t;

#define PROTO_FLAG_TARED 0x01U
#define PROTO_FLAG_ARMED 0x02U   /* break detection armed */
#define PROTO_FLAG_BROKEN 0x04U
#define PROTO_FLAG_RESULTS 0x08U /* a result set is ready */
#define PROTO_FLAG_DRIVE_ON 0x10U
#define PROTO_FLAG_ESTOP 0x20U
#define PROTO_FLAG_LIMIT 0x40U   /* a travel limit switch is active */
#define PROTO_FLAG_PEER_OK 0x80U /* plant heartbeat and sensor frames on time */

typedef enum { /* HOST_CMD.command */
    PROTO_CMD_NONE = 0,
    PROTO_CMD_START = 1,       /* tare, preload, pull until break, return */
    PROTO_CMD_STOP = 2,        /* stop the crosshead now (any state) */
    PROTO_CMD_RETURN = 3,      /* go back to the test's start position */
    PROTO_CMD_TARE = 4,        /* zero the force (idle only) */
    PROTO_CMD_JOG = 5,         /* argument: velocity in nm/s; 0 stops */
    PROTO_CMD_RESULTS = 6,     /* send the result set again */
    PROTO_CMD_CLEAR_FAULT = 7, /* acknowledge a fault once its cause is gone */
} proto_cmd_t;

/* EMCY error codes: CiA 301/402 codes where one fits, 0xFFxx manufacturer-specific. */
#define PROTO_EMCY_NO_ERROR 0x0000U      /* error reset */
#define PROTO_EMCY_DRIVE_FAULT 0x5000U   /* device hardware: the drive reported a fault */
#define PROTO_EMCY_SENSOR_LOST 0x7300U   /* sensor: sensor frames missing */
#define PROTO_EMCY_ENCODER 0x7305U       /* incremental sensor: the position jumped (CiA 402) */
#define PROTO_EMCY_SENSOR_RANGE 0x7310U  /* sensor: ADC at its rail (saturated, or an open bridge) */
#define PROTO_EMCY_HEARTBEAT 0x8130U     /* heartbeat of the plant lost */
#define PROTO_EMCY_BUS_OFF 0x8140U       /* recovered from bus-off (sent once back on the bus) */
#define PROTO_EMCY_PROTOCOL 0x8210U      /* PDO not processed: length error */
#define PROTO_EMCY_STALL 0x8611U         /* following error: commanded motion, none seen */
#define PROTO_EMCY_TRAVEL_LIMIT 0x8612U  /* reference limit: switch or soft limit */
#define PROTO_EMCY_OVERLOAD 0xFF01U      /* force above the load cell's rating */
#define PROTO_EMCY_ESTOP 0xFF02U         /* emergency stop input */
#define PROTO_EMCY_HOST_LOST 0xFF03U     /* the console's heartbeat lost while the machine worked */

/* Why a host command was refused. The controller answers every refused
 * HOST_CMD with an EMCY of code PROTO_EMCY_REFUSED(reason), the refused
 * command in its value, the state in its state byte, and the error register as
 * it stands (a refusal leaves no error behind, so no error reset follows).
 * docs/firmware.md, "Refused commands". */
typedef enum {
    PROTO_REFUSED_STATE = 1,           /* the command does not fit the state */
    PROTO_REFUSED_NO_PLANT = 2,        /* the plant is not alive: no heartbeat or samples (PEER_OK clear) */
    PROTO_REFUSED_CALIBRATION = 3,     /* the load-cell calibration is unusable (span = zero counts) */
    PROTO_REFUSED_NOT_OPERATIONAL = 4, /* NMT pre-operational: PDOs are not processed */
    PROTO_REFUSED_LIMIT = 5,           /* the motion would go into an active limit */
    PROTO_REFUSED_VALUE = 6,           /* the argument is out of range (jog speed) */
    PROTO_REFUSED_FAULT_PRESENT = 7,   /* CLEAR_FAULT while a fault cause is still present */
    PROTO_REFUSED_METHOD = 8,          /* START with a test method whose windows are crossed */
    PROTO_REFUSED_NO_RESULTS = 9,      /* RESULTS with no result set */
    PROTO_REFUSED_MOVING = 10,         /* TARE or START while the crosshead still moves */
    PROTO_REFUSED_NOT_AUTHORIZED = 11, /* a command from a node other than HOST_NODE_ID */
    PROTO_REFUSED_COUNT = 12,
} proto_refusal_t;
#define PROTO_EMCY_REFUSED_BASE 0xFF10U /* device specific (CiA 301 0xFFxx) */
#define PROTO_EMCY_REFUSED(reason) ((uint16_t)(PROTO_EMCY_REFUSED_BASE + (reason)))
/* The reason of a refusal's EMCY code, or 0 when the code is no refusal. */
static inline uint8_t proto_emcy_refusal(uint16_t code)
{
    return code > PROTO_EMCY_REFUSED_BASE && code < PROTO_EMCY_REFUSED_BASE + PROTO_REFUSED_COUNT
               ? (uint8_t)(code - PROTO_EMCY_REFUSED_BASE)
               : 0;
}

/* CiA 301 error register (EMCY byte 2) bits */
#define PROTO_ERRREG_GENERIC 0x01U
#define PROTO_ERRREG_COMMUNICATION 0x10U
#define PROTO_ERRREG_MANUFACTURER 0x80U

typedef enum { /* RESULT.index; each index has its own unit (see proto_result_units) */
    PROTO_RES_PEAK_FORCE = 0,          /* mN */
    PROTO_RES_TENSILE_STRENGTH = 1,    /* Pa */
    PROTO_RES_MODULUS = 2,             /* kPa */
    PROTO_RES_YIELD_STRESS = 3,        /* Pa */
    PROTO_RES_STRAIN_AT_YIELD = 4,     /* ppm (1e-6) */
    PROTO_RES_STRAIN_AT_BREAK = 5,     /* ppm */
    PROTO_RES_ELONGATION_AT_BREAK = 6, /* nm */
    PROTO_RES_ELONGATION_AT_PEAK = 7,  /* nm */
    PROTO_RES_POSITION_AT_PEAK = 8,    /* nm, crosshead */
    PROTO_RES_FORCE_AT_BREAK = 9,      /* mN */
    PROTO_RES_TOE_OFFSET = 10,         /* nm, corrected zero of elongation */
    PROTO_RES_TEST_TIME = 11,          /* ms, from the end of preload to break */
    PROTO_RES_MODULUS_CHORD = 12,      /* kPa, each method on its own (MODULUS: the selected one) */
    PROTO_RES_MODULUS_REGRESSION = 13, /* kPa */
    PROTO_RES_MODULUS_AUTO_SEGMENT = 14, /* kPa */
    PROTO_RES_MODULUS_FORCE_WINDOW = 15, /* kPa */
    PROTO_RES_ELONGATION_AT_YIELD = 16, /* nm */
    PROTO_RES_FORCE_AT_YIELD = 17,     /* mN */
    PROTO_RES_COUNT = 18,              /* at most 32: ResultIndex has 5 bits */
} proto_result_index_t;

typedef enum { /* RESULT.method */
    PROTO_METHOD_NONE = 0,
    PROTO_METHOD_MAXIMUM = 1,        /* largest (filtered) reading */
    PROTO_METHOD_PEAK_OVER_AREA = 2, /* peak force / initial neck cross-section */
    PROTO_METHOD_CHORD = 3,          /* ISO 527 chord between two strains */
    PROTO_METHOD_REGRESSION = 4,     /* least squares over the strain window */
    PROTO_METHOD_AUTO_SEGMENT = 5,   /* steepest straight segment */
    PROTO_METHOD_FORCE_WINDOW = 6,
    PROTO_METHOD_LOCAL_MAXIMUM = 7,  /* first local maximum followed by a dip */
    PROTO_METHOD_OFFSET = 8,         /* 0.2 % offset line */
    PROTO_METHOD_BREAK_DROP = 9,     /* force fell below a % of the peak */
    PROTO_METHOD_BREAK_SHARP = 10,   /* sharp drop between two readings */
    PROTO_METHOD_AT_BREAK = 11,      /* value at the detected break */
    PROTO_METHOD_TOE = 12,           /* toe compensation (ASTM D638) */
    PROTO_METHOD_CLOCK = 13,
    PROTO_METHOD_COUNT = 14,         /* at most 32: Method has 5 bits */
} proto_method_t;

/* RESULT.quality bits (6). A result without VALID is not a value: its method
 * says what was tried, FEW_POINTS why it failed, else the point or window was
 * not on the curve (no yield, a window beyond the break). */
#define PROTO_QUALITY_VALID 0x01U       /* the result was computed and stands */
#define PROTO_QUALITY_BELOW_RANGE 0x02U /* force below the load cell's verified range */
#define PROTO_QUALITY_CROSSHEAD 0x04U   /* strain from crosshead travel, not an extensometer */
#define PROTO_QUALITY_COMPLIANCE 0x08U  /* the frame's compliance was subtracted from that travel */
#define PROTO_QUALITY_TOE 0x10U         /* measured from the toe-compensated zero (ASTM D638); on the toe
                                           offset: a toe was detected in the modulus strain window */
#define PROTO_QUALITY_FEW_POINTS 0x20U  /* the method's window held too few points: not valid */
#define PROTO_QUALITY_MASK 0x3FU

/* ---- messages ------------------------------------------------------------- */
typedef struct { uint8_t command; uint8_t node; } proto_nmt_t;
typedef struct { uint8_t counter; } proto_sync_t;
typedef struct { uint8_t state; } proto_heartbeat_t;
typedef struct {
    uint16_t code;
    uint8_t error_register;
    uint8_t state;  /* controller state when the fault struck */
    int32_t value;  /* what tripped it: force mN, position nm, silence ticks, ... */
} proto_emcy_t;
typedef struct {
    uint8_t state;
    uint8_t flags;       /* PROTO_FLAG_* */
    uint16_t fault_code; /* active EMCY code, 0 when none */
    uint32_t tick;       /* controller ticks since boot */
} proto_status_t;
typedef struct {
    int32_t force_mN;
    uint16_t time_ms; /* sample time, controller ticks modulo 65536 */
    uint8_t seq;      /* telemetry sample counter, modulo 256 */
    uint8_t state;
} proto_telem_force_t;
/* TELEM_MOTION has no counter of its own: it always directly follows the
 * TELEM_FORCE frame of the same sample. */
typedef struct { int32_t position_nm; int32_t extension_nm; } proto_telem_motion_t;
typedef struct {
    uint8_t index;   /* proto_result_index_t, 5 bits */
    uint8_t method;  /* proto_method_t, 5 bits */
    uint8_t quality; /* PROTO_QUALITY_*, 6 bits */
    int32_t value;   /* in the index's unit */
    uint8_t total;   /* results in this set */
    uint8_t set_seq; /* which result set (test counter, modulo 256) */
} proto_result_t;
typedef struct {
    int32_t encoder_counts;
    int32_t adc_counts; /* signed 24-bit */
    uint8_t inputs;     /* HAL_IN_* bits, 4 bits */
    uint8_t seq;        /* modulo 16 */
} proto_sensor_t;
/* source: the sending node's id (a CAN frame does not say who sent it; the
 * controller takes commands from its host's id only: HOST_NODE_ID). */
typedef struct { uint8_t command; int32_t argument; uint8_t source; } proto_host_cmd_t;
typedef struct { int32_t velocity_nm_per_s; bool enable; uint8_t seq; } proto_drive_cmd_t;
/* Expedited SDO (CiA 301): command specifier byte, index, subindex, 4 data bytes. */
typedef struct { uint8_t command; uint16_t index; uint8_t subindex; uint32_t data; } proto_sdo_t;

/* SDO command specifiers and abort codes used by the parameter server */
#define PROTO_SDO_CCS_DOWNLOAD 0x23U /* initiate download, expedited, size indicated, 4 bytes */
#define PROTO_SDO_SCS_DOWNLOAD 0x60U /* download response */
#define PROTO_SDO_CCS_UPLOAD 0x40U   /* initiate upload request */
#define PROTO_SDO_SCS_UPLOAD 0x43U   /* upload response, expedited, 4 bytes */
#define PROTO_SDO_ABORT 0x80U
#define PROTO_SDO_ABORT_CS 0x05040001U       /* command specifier not valid */
#define PROTO_SDO_ABORT_NO_OBJECT 0x06020000U /* object does not exist */
#define PROTO_SDO_ABORT_NO_SUB 0x06090011U    /* sub-index does not exist */
#define PROTO_SDO_ABORT_RANGE_HIGH 0x06090031U
#define PROTO_SDO_ABORT_RANGE_LOW 0x06090032U
#define PROTO_SDO_ABORT_STATE 0x08000022U     /* not now: device state */
#define PROTO_SDO_ABORT_READ_ONLY 0x06010002U

typedef enum {
    PROTO_OK = 0,
    PROTO_E_ID = -1,    /* not this message */
    PROTO_E_DLC = -2,   /* wrong length */
    PROTO_E_VALUE = -3, /* a field out of its range */
    PROTO_E_FLAGS = -4, /* RTR, error or extended frame where none is allowed */
} proto_err_t;

void proto_encode_nmt(struct can_frame *f, const proto_nmt_t *m);
void proto_encode_sync(struct can_frame *f, const proto_sync_t *m);
void proto_encode_heartbeat(struct can_frame *f, uint8_t node, const proto_heartbeat_t *m);
void proto_encode_emcy(struct can_frame *f, uint8_t node, const proto_emcy_t *m);
void proto_encode_status(struct can_frame *f, const proto_status_t *m);
void proto_encode_telem_force(struct can_frame *f, const proto_telem_force_t *m);
void proto_encode_telem_motion(struct can_frame *f, const proto_telem_motion_t *m);
void proto_encode_result(struct can_frame *f, const proto_result_t *m);
void proto_encode_sensor(struct can_frame *f, const proto_sensor_t *m);
void proto_encode_host_cmd(struct can_frame *f, const proto_host_cmd_t *m);
void proto_encode_drive_cmd(struct can_frame *f, const proto_drive_cmd_t *m);
void proto_encode_sdo(struct can_frame *f, uint32_t cob_id, const proto_sdo_t *m);

proto_err_t proto_decode_nmt(const struct can_frame *f, proto_nmt_t *m);
proto_err_t proto_decode_sync(const struct can_frame *f, proto_sync_t *m);
proto_err_t proto_decode_heartbeat(const struct can_frame *f, uint8_t node, proto_heartbeat_t *m);
proto_err_t proto_decode_emcy(const struct can_frame *f, uint8_t node, proto_emcy_t *m);
proto_err_t proto_decode_status(const struct can_frame *f, proto_status_t *m);
proto_err_t proto_decode_telem_force(const struct can_frame *f, proto_telem_force_t *m);
proto_err_t proto_decode_telem_motion(const struct can_frame *f, proto_telem_motion_t *m);
proto_err_t proto_decode_result(const struct can_frame *f, proto_result_t *m);
proto_err_t proto_decode_sensor(const struct can_frame *f, proto_sensor_t *m);
proto_err_t proto_decode_host_cmd(const struct can_frame *f, proto_host_cmd_t *m);
proto_err_t proto_decode_drive_cmd(const struct can_frame *f, proto_drive_cmd_t *m);
proto_err_t proto_decode_sdo(const struct can_frame *f, uint32_t cob_id, proto_sdo_t *m);

/* ---- the table behind the codec (proto.def; its text: proto_text.h) ------- */
#define PROTO_MUX_NONE (-1)  /* an ordinary signal */
#define PROTO_MUX_SWITCH (-2) /* the multiplexor itself */
/* The value of the object the multiplexor names (SDO data): always packed, raw;
 * the DBC has one signal per object in its place (firmware/params.def). */
#define PROTO_MUX_OBJECT (-3)

typedef struct {
    uint8_t start_bit; /* Intel bit numbering: bit 0 = LSB of byte 0 */
    uint8_t length;    /* bits */
    bool is_signed;
    int8_t mux;        /* PROTO_MUX_NONE, _SWITCH, _OBJECT or the mux value */
} proto_signal_t;

typedef struct {
    uint32_t id;
    uint8_t dlc;
    uint8_t signal_count;
    const proto_signal_t *signals;
} proto_message_t;

/* In proto.def's order, which proto_text.h's tables share. */
extern const proto_message_t proto_messages[];
extern const uint32_t proto_message_count;

/* The table entry for a COB-ID, or NULL. */
const proto_message_t *proto_message_find(uint32_t id);

/* Generic table-driven packing of raw signal values (in the order of the
 * message's signals; for a multiplexed message only the signals of the
 * multiplexor's value are used). */
void proto_pack(const proto_message_t *msg, const int32_t *raw, struct can_frame *f);
void proto_unpack(const proto_message_t *msg, const struct can_frame *f, int32_t *raw);

#endif /* PROTO_H */

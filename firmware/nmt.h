/* nmt.h - the controller's NMT slave and heartbeat producer (CiA 301), node 1.
 *
 * At init the node sends its boot-up heartbeat (state 0) and, being
 * self-starting, goes straight to OPERATIONAL; then one heartbeat every
 * NMT_HEARTBEAT_TICKS with the state in force. NMT commands addressed to node 1
 * or to all (0) switch the state: START -> operational, PRE-OPERATIONAL, STOP
 * -> stopped, RESET NODE / RESET COMMUNICATION -> the controller resets (the
 * module only reports it). What each state allows is the controller's business:
 * operational - everything; pre-operational - SDO, no PDO (no host commands, no
 * telemetry), motor stopped; stopped - NMT and heartbeat only, motor stopped.
 * SYNC and the drive command go on in every state: they are the machine's time
 * base and the drive's keep-alive (a drive command with enable=0). */
#ifndef NMT_H
#define NMT_H

#include <stdbool.h>          /* bool */
#include <stdint.h>           /* uint8_t, uint32_t */
#include "proto/can_frame.h"  /* struct can_frame */

#define NMT_HEARTBEAT_TICKS 100 /* producer heartbeat time, ms */

typedef enum {
    NMT_NONE = 0,        /* nothing for the controller to do */
    NMT_NOT_FOR_US = 1,  /* addressed to another node */
    NMT_MALFORMED = 2,   /* bad length, flags or command: dropped, counted */
    NMT_STATE_CHANGED = 3,
    NMT_RESET_NODE = 4,  /* reset the application and the parameters */
    NMT_RESET_COMM = 5,  /* reset communication (counters), keep the parameters */
} nmt_action_t;

typedef struct {
    uint8_t state;       /* proto_hb_state_t */
    uint32_t next_hb_tick;
    uint32_t commands;
    uint32_t malformed;
} nmt_t;

/* Boot: *bootup is the boot-up heartbeat to send now; the node is then operational. */
void nmt_init(nmt_t *n, uint32_t now, struct can_frame *bootup);
nmt_action_t nmt_handle(nmt_t *n, const struct can_frame *f);
/* True when *hb is a heartbeat to send this tick. */
bool nmt_tick(nmt_t *n, uint32_t now, struct can_frame *hb);
bool nmt_operational(const nmt_t *n);
/* SDO is served in operational and pre-operational. */
bool nmt_sdo_allowed(const nmt_t *n);

#endif /* NMT_H */

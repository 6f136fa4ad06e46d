/* sdo.h - the expedited SDO server (CiA 301) over the parameter table, node 1.
 *
 * Requests on 0x601, answers on 0x581; every parameter of params.def is an
 * object at its od_index, subindex 0, INTEGER32.
 *   download 0x23 / 0x2B / 0x2F (expedited, size indicated, 4 / 2 / 1 bytes):
 *     1 and 2 byte values are sign-extended (INTEGER8/16 into INTEGER32);
 *     answered 0x60, or an abort;
 *   upload 0x40: answered 0x43 with the 4 bytes;
 *   abort from the client (0x80): nothing is in progress, so nothing to answer.
 * Aborts: command specifier not valid (anything else, 3-byte downloads
 * included), object does not exist, subindex does not exist, value too high /
 * too low, device state (a PARAM_IDLE object while a test runs). The store is
 * written only after every check has passed: an aborted request changes nothing. */
#ifndef SDO_H
#define SDO_H

#include <stdbool.h>            /* bool */
#include <stdint.h>             /* uint32_t */
#include "proto/can_frame.h"    /* struct can_frame */
#include "params.h"             /* param_id_t */

typedef enum {
    SDO_NO_REPLY = 0,  /* client abort: nothing to say */
    SDO_MALFORMED = 1, /* not a valid SDO frame (length, flags): dropped, counted */
    SDO_REPLIED = 2,   /* *reply holds the answer (a response or an abort) */
    SDO_WRITTEN = 3,   /* replied, and a parameter changed */
} sdo_result_t;

typedef struct {
    uint32_t requests;
    uint32_t uploads;
    uint32_t downloads; /* successful */
    uint32_t aborts;
    uint32_t malformed;
    uint32_t last_abort; /* the last abort code sent */
    param_id_t last_written;
} sdo_t;

void sdo_init(sdo_t *s);
/* One request frame (id 0x601). test_running: whether PARAM_IDLE objects refuse. */
sdo_result_t sdo_handle(sdo_t *s, const struct can_frame *req, bool test_running, struct can_frame *reply);

#endif /* SDO_H */

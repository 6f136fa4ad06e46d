/* canlog.h - CAN frames to a log in can-utils' `candump -l` format.
 *
 *   (0000000001.000123) vcan0 181#0011223344556677
 *
 * one frame a line, readable by canplayer, log2asc and python-can's
 * CanutilsLogReader. Timestamps are machine time (the SYNC count), so a
 * lockstep run's log is the same byte for byte on every run with one seed. */
#ifndef CANLOG_H
#define CANLOG_H

#include <stdint.h>            /* uint64_t */
#include <stdio.h>             /* FILE */
#include "proto/can_frame.h"   /* struct can_frame */

/* Append one frame at time_us on interface `iface` ("vcan0"). */
void canlog_write(FILE *fp, uint64_t time_us, const char *iface, const struct can_frame *f);

#endif /* CANLOG_H */

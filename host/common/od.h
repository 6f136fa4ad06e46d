/* od.h - the controller's object dictionary for outside tools, from firmware/params.def.
 *
 * The firmware's table (param_table) carries what the controller needs; the
 * host adds the text that only tools read: the unit each object's integer is
 * stored in, and the EDS (CiA 306) that CANopen tools load, written from the
 * table (`tensile eds` -> docs/tensile.eds), never by hand. Every object is
 * an INTEGER32 at subindex 0 of its index (a VAR), read and written by
 * expedited SDO. */
#ifndef OD_H
#define OD_H

#include <stddef.h>          /* size_t */
#include <stdio.h>           /* FILE */
#include "firmware/params.h" /* param_id_t */

/* The unit of the stored integer, what SDO carries ("nm" for travel_min_mm);
 * "" for a plain number. */
const char *od_stored_unit(param_id_t id);
/* 1/scale as decimal text ("0.000001" for 1000000): the factor from the
 * stored integer to the key's unit, as the EDS and the DBC write it. */
void od_factor_text(char *buf, size_t n, int32_t scale);
/* The whole EDS; 0, or -1 when the stream failed. */
int od_write_eds(FILE *out);

#endif /* OD_H */

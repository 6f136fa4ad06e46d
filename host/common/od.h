/* od.h - the controller's object dictionary for outside tools, from firmware/params.def.
 *
 * The firmware's table (param_table) carries what the controller needs; the
 * host adds the text that only tools read: the unit each object's integer is
 * stored in. Every object is an INTEGER32 at subindex 0 of its index. */
#ifndef OD_H
#define OD_H

#include "firmware/params.h" /* param_id_t */

/* The unit of the stored integer, what SDO carries ("nm" for travel_min_mm);
 * "" for a plain number. */
const char *od_stored_unit(param_id_t id);

#endif /* OD_H */

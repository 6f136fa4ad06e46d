/* params.h - the controller's parameters: one table (params.def), one store.
 *
 * Values are stored as int32_t in the unit that the ID's name carries. Every
 * change goes through param_set(), which checks range and access; the SDO
 * server and the host reach the table only through these calls. */
#ifndef PARAMS_H
#define PARAMS_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* int32_t, uint16_t */

typedef enum { PARAM_ANY = 0, PARAM_IDLE = 1 } param_access_t;

typedef enum {
#define PARAM(id, od, key, unit, scale, stored, min, max, def, access, help) PARAM_##id,
#include "params.def"
#undef PARAM
    PARAM_COUNT
} param_id_t;

typedef struct {
    uint16_t od_index;
    const char *key;
    const char *unit;
    int32_t scale;
    int32_t min, max, def;
    uint8_t access; /* param_access_t */
    const char *help;
} param_desc_t;

typedef enum {
    PARAM_OK = 0,
    PARAM_E_UNKNOWN = -1,   /* no such parameter */
    PARAM_E_LOW = -2,       /* below min */
    PARAM_E_HIGH = -3,      /* above max */
    PARAM_E_BUSY = -4,      /* a test runs and the parameter is PARAM_IDLE */
} param_status_t;

extern const param_desc_t param_table[PARAM_COUNT];

/* Load every default: the table's, or the board's where it set one. */
void param_reset(void);
/* The board's default for one parameter, in place of the table's from the next
 * param_reset() on (ctl_init() and NMT reset-node included), as a controller
 * board's stored configuration would be: the same firmware on another carrier.
 * The host runner calls it before ctl_init(); the table (`tensile params`)
 * keeps the factory value. PARAM_OK, or why not (the value is checked as
 * param_set() checks it). */
param_status_t param_set_default(param_id_t id, int32_t value);
/* The default param_reset() loads. */
int32_t param_default(param_id_t id);
int32_t param_get(param_id_t id);
/* test_running: whether the sequence is outside IDLE (PARAM_IDLE keys refuse then). */
param_status_t param_set(param_id_t id, int32_t value, bool test_running);
/* PARAM_COUNT when not found. */
param_id_t param_find_od(uint16_t od_index);
param_id_t param_find_key(const char *key);

#endif /* PARAMS_H */

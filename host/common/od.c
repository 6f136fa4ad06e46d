/* od.c - the controller's object dictionary for outside tools (see od.h). */
#include "od.h"

static const char *const stored_unit[PARAM_COUNT] = {
#define PARAM(id, od, key, unit, scale, stored, min, max, def, access, help) [PARAM_##id] = stored,
#include "firmware/params.def"
#undef PARAM
};

const char *od_stored_unit(param_id_t id)
{
    return id < PARAM_COUNT ? stored_unit[id] : "";
}

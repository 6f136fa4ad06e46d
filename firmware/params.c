/* params.c - the parameter table and its store (see params.h). */
#include "params.h"
#include <string.h> /* strcmp */

const param_desc_t param_table[PARAM_COUNT] = {
#define PARAM(id, od, key_, unit_, scale_, stored_, min_, max_, def_, access_, help_) \
    { od, key_, unit_, scale_, min_, max_, def_, access_, help_ },
#include "params.def"
#undef PARAM
};

static int32_t param_values[PARAM_COUNT];
static int32_t board_default[PARAM_COUNT];
static bool board_set[PARAM_COUNT];

int32_t param_default(param_id_t id)
{
    if (id >= PARAM_COUNT)
        return 0;
    return board_set[id] ? board_default[id] : param_table[id].def;
}

param_status_t param_set_default(param_id_t id, int32_t value)
{
    if (id >= PARAM_COUNT)
        return PARAM_E_UNKNOWN;
    if (value < param_table[id].min)
        return PARAM_E_LOW;
    if (value > param_table[id].max)
        return PARAM_E_HIGH;
    board_default[id] = value;
    board_set[id] = true;
    return PARAM_OK;
}

void param_reset(void)
{
    for (uint32_t i = 0; i < PARAM_COUNT; i++)
        param_values[i] = param_default((param_id_t)i);
}

int32_t param_get(param_id_t id)
{
    return (id < PARAM_COUNT) ? param_values[id] : 0;
}

param_status_t param_set(param_id_t id, int32_t value, bool test_running)
{
    if (id >= PARAM_COUNT)
        return PARAM_E_UNKNOWN;
    const param_desc_t *d = &param_table[id];
    if (test_running && d->access == PARAM_IDLE)
        return PARAM_E_BUSY;
    if (value < d->min)
        return PARAM_E_LOW;
    if (value > d->max)
        return PARAM_E_HIGH;
    param_values[id] = value;
    return PARAM_OK;
}

param_id_t param_find_od(uint16_t od_index)
{
    for (uint32_t i = 0; i < PARAM_COUNT; i++)
        if (param_table[i].od_index == od_index)
            return (param_id_t)i;
    return PARAM_COUNT;
}

param_id_t param_find_key(const char *key)
{
    for (uint32_t i = 0; i < PARAM_COUNT; i++)
        if (strcmp(param_table[i].key, key) == 0)
            return (param_id_t)i;
    return PARAM_COUNT;
}

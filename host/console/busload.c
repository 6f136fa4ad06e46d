/* busload.c - classical CAN bus load of the machine's traffic (see busload.h). */
#include "busload.h"
#include <string.h>              /* memset */
#include "firmware/nmt.h"        /* NMT_HEARTBEAT_TICKS */
#include "proto/proto.h"         /* PROTO_ID_*, proto_message_find */
#include "proto/proto_text.h"    /* proto_message_text */
#include "firmware/params.h"     /* param_table: the telemetry period's default */
#include "firmware/telemetry.h"  /* TELE_STATUS_TICKS */
#include "host/common/hparams.h" /* hparam_table: the plant heartbeat's default */

uint32_t busload_frame_bits(bool extended, bool remote, uint8_t dlc)
{
    uint32_t data_bits = remote ? 0U : 8U * (dlc > 8 ? 8U : dlc);
    uint32_t stuffed = (extended ? 54U : 34U) + data_bits; /* SOF .. CRC */
    uint32_t fixed = (extended ? 67U : 47U) + data_bits;   /* the whole frame + intermission */
    return fixed + (stuffed - 1U) / 4U;
}

void busload_init(busload_t *bl)
{
    memset(bl, 0, sizeof *bl);
}

int busload_add(busload_t *bl, const busload_stream_t *s)
{
    if (bl->count >= BUSLOAD_MAX_STREAMS || s->dlc > 8 || s->period_us == 0)
        return -1;
    bl->streams[bl->count++] = *s;
    return 0;
}

uint64_t busload_bits_per_s(const busload_t *bl)
{
    /* Each stream rounded up to whole bits per second: the load is never understated. */
    uint64_t total = 0;
    for (uint32_t i = 0; i < bl->count; i++) {
        const busload_stream_t *s = &bl->streams[i];
        uint64_t bits = busload_frame_bits(s->extended, s->remote, s->dlc);
        total += (bits * 1000000U + s->period_us - 1U) / s->period_us;
    }
    return total;
}

uint32_t busload_ppm(const busload_t *bl, uint32_t bitrate_bps)
{
    if (bitrate_bps == 0)
        return UINT32_MAX;
    uint64_t ppm = (busload_bits_per_s(bl) * 1000000U + bitrate_bps - 1U) / bitrate_bps;
    return ppm > UINT32_MAX ? UINT32_MAX : (uint32_t)ppm;
}

void busload_machine_defaults(busload_machine_cfg_t *cfg)
{
    cfg->tick_us = 1000;
    cfg->telemetry_period_ms = (uint32_t)param_table[PARAM_TELEMETRY_PERIOD_MS].def;
    cfg->status_period_ms = TELE_STATUS_TICKS;
    cfg->controller_heartbeat_ms = NMT_HEARTBEAT_TICKS;
    cfg->plant_heartbeat_ms = (uint32_t)hparam_table[HPARAM_PLANT_HEARTBEAT_MS].def;
    cfg->host_heartbeat_ms = 0;
}

static int add_msg(busload_t *bl, uint32_t id, uint32_t period_us)
{
    const proto_message_t *m = proto_message_find(id);
    if (m == NULL || period_us == 0)
        return -1;
    busload_stream_t s = { .name = proto_message_text(m)->name, .id = id, .dlc = m->dlc, .period_us = period_us };
    return busload_add(bl, &s);
}

int busload_machine(busload_t *bl, const busload_machine_cfg_t *cfg)
{
    busload_init(bl);
    uint32_t tick = cfg->tick_us;
    if (tick == 0)
        return -1;
    int bad = add_msg(bl, PROTO_ID_SYNC, tick);
    bad |= add_msg(bl, PROTO_ID_DRIVE_CMD, tick);
    bad |= add_msg(bl, PROTO_ID_SENSOR, tick);
    if (cfg->telemetry_period_ms > 0) {
        bad |= add_msg(bl, PROTO_ID_TELEM_FORCE, cfg->telemetry_period_ms * tick);
        bad |= add_msg(bl, PROTO_ID_TELEM_MOTION, cfg->telemetry_period_ms * tick);
    }
    bad |= add_msg(bl, PROTO_ID_STATUS, cfg->status_period_ms * tick);
    bad |= add_msg(bl, PROTO_ID_HEARTBEAT(PROTO_NODE_CONTROLLER), cfg->controller_heartbeat_ms * tick);
    if (cfg->plant_heartbeat_ms > 0)
        bad |= add_msg(bl, PROTO_ID_HEARTBEAT(PROTO_NODE_PLANT), cfg->plant_heartbeat_ms * tick);
    if (cfg->host_heartbeat_ms > 0)
        bad |= add_msg(bl, PROTO_ID_HEARTBEAT(PROTO_NODE_HOST), cfg->host_heartbeat_ms * tick);
    return bad ? -1 : 0;
}

uint32_t busload_fit_telemetry_ms(const busload_machine_cfg_t *cfg, uint32_t bitrate_bps,
                                  uint32_t limit_ppm, uint32_t max_period_ms)
{
    busload_machine_cfg_t c = *cfg;
    busload_t bl;
    /* The load falls as the period grows: the first period that fits is the
     * one that decimates the least. */
    for (uint32_t p = cfg->telemetry_period_ms ? cfg->telemetry_period_ms : 1U; p <= max_period_ms; p++) {
        c.telemetry_period_ms = p;
        if (busload_machine(&bl, &c) != 0)
            return 0;
        if (busload_ppm(&bl, bitrate_bps) <= limit_ppm)
            return p;
    }
    return 0;
}

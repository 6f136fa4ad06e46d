/* busload.h - how much of a classical CAN bus the machine's traffic takes.
 *
 * A classical frame's length on the wire, worst case (every stuff bit that
 * the bit pattern can force), in bits, for n data bytes (0 for a remote frame):
 *   11-bit id: 47 + 8n + floor((34 + 8n - 1) / 4)
 *   29-bit id: 67 + 8n + floor((54 + 8n - 1) / 4)
 * 47 (67) bits are SOF, arbitration, control, CRC, CRC delimiter, ACK slot
 * and delimiter, EOF and the 3-bit intermission; the first 34 + 8n (54 + 8n)
 * of them, SOF to CRC, are stuffed: after 5 equal bits comes one stuff bit,
 * and a stuff bit starts the next run, so at most one per 4 bits after the
 * first (Davis, Burns, Bril, Lukkien 2007, "CAN schedulability analysis
 * refuted, revisited and revised", eq. 7). 8 data bytes: 135 (160) bits.
 *
 * The machine's traffic (busload_machine) is what the controller and the plant
 * send in a running test: per 1 ms tick SYNC, DRIVE_CMD and SENSOR; one
 * TELEM_FORCE + TELEM_MOTION pair per telemetry period; STATUS and the
 * heartbeats at their periods. The one-off frames (SDO at configuration, the
 * RESULT set, EMCY) are left out: they are bursts, not load. */
#ifndef BUSLOAD_H
#define BUSLOAD_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* uint8_t, uint32_t */

#define BUSLOAD_MAX_STREAMS 16
#define BUSLOAD_LIMIT_PPM 500000U /* the budget: half the bus (ppm of the bit rate) */

/* One periodic frame. */
typedef struct {
    const char *name;
    uint32_t id;
    uint8_t dlc;
    bool extended;
    bool remote;
    uint32_t period_us; /* one frame every period_us */
} busload_stream_t;

typedef struct {
    busload_stream_t streams[BUSLOAD_MAX_STREAMS];
    uint32_t count;
} busload_t;

/* The settings that shape the machine's traffic. */
typedef struct {
    uint32_t tick_us;             /* SYNC period: 1000 */
    uint32_t telemetry_period_ms; /* PARAM_TELEMETRY_PERIOD_MS */
    uint32_t status_period_ms;    /* TELE_STATUS_TICKS */
    uint32_t controller_heartbeat_ms; /* NMT_HEARTBEAT_TICKS */
    uint32_t plant_heartbeat_ms;  /* plant_heartbeat_ms; 0 = none */
    uint32_t host_heartbeat_ms;   /* 0 = the console sends none */
} busload_machine_cfg_t;

/* Worst-case bits of one frame on the wire, intermission included. */
uint32_t busload_frame_bits(bool extended, bool remote, uint8_t dlc);

void busload_init(busload_t *bl);
/* Returns 0, or -1 when the table is full or the stream is malformed (dlc > 8, period 0). */
int busload_add(busload_t *bl, const busload_stream_t *s);
/* Bits per second of every stream together (worst case). */
uint64_t busload_bits_per_s(const busload_t *bl);
/* The load at bitrate_bps, in ppm (1 000 000 = a full bus), rounded up. */
uint32_t busload_ppm(const busload_t *bl, uint32_t bitrate_bps);

/* The machine's defaults for the settings that are not parameters. */
void busload_machine_defaults(busload_machine_cfg_t *cfg);
/* The machine's traffic for cfg; 0, or -1 for a period of 0 where one is needed. */
int busload_machine(busload_t *bl, const busload_machine_cfg_t *cfg);
/* The shortest telemetry period, no shorter than cfg's, that keeps the load
 * at bitrate_bps within limit_ppm (telemetry is decimated to fit); 0 when even
 * the traffic without telemetry does not fit, or up to max_period_ms would not. */
uint32_t busload_fit_telemetry_ms(const busload_machine_cfg_t *cfg, uint32_t bitrate_bps,
                                  uint32_t limit_ppm, uint32_t max_period_ms);

#endif /* BUSLOAD_H */

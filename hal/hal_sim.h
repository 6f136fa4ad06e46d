/* hal_sim.h - the HAL (hal.h) over CAN: the simulated controller board.
 *
 * The firmware's sensors and drive are the plant node's, reached over the bus
 * as a controller board reaches a networked servo drive and load-cell
 * amplifier. Use:
 *   hal_sim_attach(port);   once, before ctl_init() (also resets everything here)
 *   each tick: hal_sim_tick(); ctl_tick();
 * hal_sim_tick() is the timer interrupt: ticks++, then it drains the port:
 *   SENSOR (0x182)          -> the newest sample (fresh until read), seq gaps counted;
 *   plant HEARTBEAT (0x702) -> the peer-silence counter restarts;
 *   a SENSOR or plant heartbeat that does not decode -> counted, dropped;
 *   every other frame       -> a FIFO of HAL_SIM_FIFO_LEN frames for
 *                              hal_can_receive(); when full, the new frame is
 *                              dropped and counted as an overrun.
 * hal_drive_write() sends DRIVE_CMD (with its own sequence counter) at once;
 * hal_can_send() sends on the port at once. Static memory only, one instance. */
#ifndef HAL_SIM_H
#define HAL_SIM_H

#include <stdbool.h>  /* bool */
#include <stdint.h>   /* uint32_t */
#include "can_port.h" /* can_port_t */

#define HAL_SIM_FIFO_LEN 64 /* frames; a power of two */

typedef struct {
    uint32_t rx_frames;      /* frames drained from the port */
    uint32_t sensor_frames;  /* good SENSOR frames */
    uint32_t heartbeats;     /* good plant heartbeats */
    uint32_t malformed;      /* plant frames (SENSOR, heartbeat) that did not decode */
    uint32_t fifo_frames;    /* frames queued for hal_can_receive() */
    uint32_t fifo_overruns;  /* frames lost because the FIFO was full */
    uint32_t seq_gaps;       /* SENSOR samples missing between two received ones */
    uint32_t samples_overwritten; /* fresh samples replaced before the firmware read them */
    uint32_t tx_frames;      /* frames sent (drive commands included) */
    uint32_t tx_failed;      /* sends the port refused or could not deliver */
    uint32_t drive_cmds;     /* DRIVE_CMD frames sent */
    uint32_t bus_off_lost;   /* frames that passed while the port was bus-off */
} hal_sim_stats_t;

/* Attach the firmware's port (NULL detaches) and reset ticks, sample, FIFO, stats. */
void hal_sim_attach(can_port_t *port);
/* The 1 kHz timer interrupt: ticks++, then drain the port. */
void hal_sim_tick(void);
const hal_sim_stats_t *hal_sim_stats(void);
/* Fault injection: the CAN controller goes bus-off (true) or has recovered
 * (false). While off, every frame on the port is lost both ways, sends fail
 * and hal_can_bus_off() says so (the 128 x 11 recessive bits of ISO
 * 11898-1's recovery are the caller's to time). */
void hal_sim_set_bus_off(bool off);

#endif /* HAL_SIM_H */

/* mps2_tick.h - SysTick: the 1 kHz tick on the wall clock (paced), or a
 * free-running counter of processor clocks while the host steps the ticks
 * (lockstep), which measures what one tick costs. */
#ifndef MPS2_TICK_H
#define MPS2_TICK_H

#include <stdint.h> /* uint32_t */

#define MPS2_TICK_HZ 1000U /* real time: one tick, 1 ms of machine time, per ms */

/* A SysTick interrupt hz times a second (1..1000); each tick is 1 ms of
 * machine time whatever the rate, as `tensile firmware --rate` has it. */
void mps2_tick_paced(uint32_t hz);
/* The paced period in us. */
uint32_t mps2_tick_period_us(void);
/* No interrupt: a 24-bit down-counter of processor clocks. */
void mps2_tick_free(void);
/* Paced: the periods elapsed since the last call (0 when none); *late_clocks
 * the clocks since the latest of them began. */
uint32_t mps2_tick_take(uint32_t *late_clocks);
/* The counter now (it counts down). */
uint32_t mps2_tick_counter(void);
/* Clocks from counter value then to counter value now (free-running: below
 * 2^24; paced: below one period). */
uint32_t mps2_tick_clocks(uint32_t then, uint32_t now);

#endif /* MPS2_TICK_H */

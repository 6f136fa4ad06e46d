/* mps2_tick.h - SysTick: the 1 kHz tick on the wall clock (paced), or a
 * free-running counter of processor clocks while the host steps the ticks
 * (lockstep), which measures what one tick costs. */
#ifndef MPS2_TICK_H
#define MPS2_TICK_H

#include <stdint.h> /* uint32_t */

#define MPS2_TICK_HZ 1000U
#define MPS2_CLOCKS_PER_TICK 25000U /* MPS2_CPU_HZ / MPS2_TICK_HZ */

/* A SysTick interrupt every 1 ms. */
void mps2_tick_paced(void);
/* No interrupt: a 24-bit down-counter of processor clocks. */
void mps2_tick_free(void);
/* Paced: the periods elapsed since the last call (0 when none); *late_clocks
 * the clocks since the latest of them began. */
uint32_t mps2_tick_take(uint32_t *late_clocks);
/* The counter now (it counts down). */
uint32_t mps2_tick_counter(void);
/* Clocks from counter value then to counter value now (free-running, < 2^24). */
uint32_t mps2_tick_clocks(uint32_t then, uint32_t now);

#endif /* MPS2_TICK_H */

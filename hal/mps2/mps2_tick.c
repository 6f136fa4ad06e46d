/* mps2_tick.c - SysTick of the Cortex-M3 (see mps2_tick.h). */
#include "mps2_tick.h"
#include "mps2_board.h" /* board_systick */
#include "mps2_regs.h"  /* SYST_* */

static volatile uint32_t periods_due; /* SysTick interrupts not yet taken */

void board_systick(void)
{
    periods_due++;
}

void mps2_tick_paced(void)
{
    SYST_CSR = 0;
    SYST_RVR = MPS2_CLOCKS_PER_TICK - 1U;
    SYST_CVR = 0;
    periods_due = 0;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_TICKINT | SYST_CSR_CLKSOURCE;
}

void mps2_tick_free(void)
{
    SYST_CSR = 0;
    SYST_RVR = SYST_MAX;
    SYST_CVR = 0;
    periods_due = 0;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_CLKSOURCE;
}

uint32_t mps2_tick_take(uint32_t *late_clocks)
{
    __asm__ volatile("cpsid i" ::: "memory");
    const uint32_t due = periods_due;
    periods_due = 0;
    const uint32_t counter = SYST_CVR;
    __asm__ volatile("cpsie i" ::: "memory");
    *late_clocks = (MPS2_CLOCKS_PER_TICK - 1U) - counter;
    return due;
}

uint32_t mps2_tick_counter(void)
{
    return SYST_CVR;
}

uint32_t mps2_tick_clocks(uint32_t then, uint32_t now)
{
    return (then - now) & SYST_MAX;
}

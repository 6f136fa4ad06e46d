/* mps2_tick.c - SysTick of the Cortex-M3 (see mps2_tick.h). */
#include "mps2_tick.h"
#include "mps2_board.h" /* board_systick */
#include "mps2_regs.h"  /* SYST_* */

static volatile uint32_t periods_due; /* SysTick interrupts not yet taken */
static uint32_t period_clocks;         /* paced: the reload period; 0 free-running */

void board_systick(void)
{
    periods_due++;
}

void mps2_tick_paced(uint32_t hz)
{
    if (hz < 1U || hz > MPS2_TICK_HZ)
        hz = MPS2_TICK_HZ;
    period_clocks = MPS2_CPU_HZ / hz;
    SYST_CSR = 0;
    SYST_RVR = period_clocks - 1U;
    SYST_CVR = 0;
    periods_due = 0;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_TICKINT | SYST_CSR_CLKSOURCE;
}

uint32_t mps2_tick_period_us(void)
{
    return period_clocks / (MPS2_CPU_HZ / 1000000U);
}

void mps2_tick_free(void)
{
    period_clocks = 0;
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
    *late_clocks = (period_clocks - 1U) - counter;
    return due;
}

uint32_t mps2_tick_counter(void)
{
    return SYST_CVR;
}

uint32_t mps2_tick_clocks(uint32_t then, uint32_t now)
{
    if (period_clocks == 0)
        return (then - now) & SYST_MAX;
    return then >= now ? then - now : then + period_clocks - now; /* reloaded once between */
}

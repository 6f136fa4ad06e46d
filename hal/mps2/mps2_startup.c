/* mps2_startup.c - reset and the vector table of the mps2-an385 port.
 *
 * board_reset copies .data from flash, clears .bss, paints the unused stack
 * with a known word (mps2_stack_high_water reads how far it was overwritten)
 * and calls board_main. A fault ends the run through semihosting with a
 * status of its own, so a crash is never taken for a result. */
#include <stdint.h>        /* uint32_t */
#include "mps2_board.h"    /* board_main, board_systick, board_uart_rx, the paint word */
#include "mps2_semihost.h" /* semihost_write0, semihost_exit */

/* From mps2.ld */
extern uint32_t _data_start[], _data_end[], _data_load[], _bss_start[], _bss_end[];
extern uint32_t _stack_bottom[], _stack_top[];

void board_reset(void);

static void board_fault(void)
{
    semihost_write0("mps2: processor fault\n");
    semihost_exit(MPS2_EXIT_FAULT);
}

/* 16 system exceptions, then the AN385's interrupts up to UART0's receive one
 * (the others stay disabled). */
__attribute__((section(".vectors"), used)) static void (*const vectors[17])(void) = {
    (void (*)(void))(uintptr_t)_stack_top,
    board_reset,
    board_fault, /* NMI */
    board_fault, /* HardFault */
    board_fault, /* MemManage */
    board_fault, /* BusFault */
    board_fault, /* UsageFault */
    0, 0, 0, 0,
    board_fault, /* SVCall */
    board_fault, /* DebugMonitor */
    0,
    board_fault, /* PendSV */
    board_systick,
    board_uart_rx, /* IRQ 0: UART0 receive */
};

/* Words from the linker's symbol a to b: the symbols are addresses, not
 * objects, so they are counted as numbers (C compares pointers only within
 * one object). */
static uint32_t words(const uint32_t *a, const uint32_t *b)
{
    return (uint32_t)(((uintptr_t)b - (uintptr_t)a) / sizeof(uint32_t));
}

void board_reset(void)
{
    const uint32_t data_words = words(_data_start, _data_end), bss_words = words(_bss_start, _bss_end);
    for (uint32_t i = 0; i < data_words; i++)
        _data_start[i] = _data_load[i];
    for (uint32_t i = 0; i < bss_words; i++)
        _bss_start[i] = 0;
    /* Paint up to a little below where this function stands: its own frame
     * and the return address must survive. */
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t *p = _stack_bottom; (uintptr_t)p < sp - 64U;)
        *p++ = MPS2_STACK_PAINT;
    board_main();
    semihost_exit(0);
}

uint32_t mps2_stack_high_water(void)
{
    const uint32_t n = words(_stack_bottom, _stack_top);
    uint32_t untouched = 0;
    while (untouched < n && _stack_bottom[untouched] == MPS2_STACK_PAINT)
        untouched++;
    return (n - untouched) * (uint32_t)sizeof(uint32_t);
}

uint32_t mps2_stack_size(void)
{
    return (uint32_t)((uintptr_t)_stack_top - (uintptr_t)_stack_bottom);
}

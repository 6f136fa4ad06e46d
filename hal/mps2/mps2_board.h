/* mps2_board.h - what the parts of the mps2-an385 port share: the entry
 * points the vector table names, the stack's paint and the exit statuses. */
#ifndef MPS2_BOARD_H
#define MPS2_BOARD_H

#include <stdint.h> /* uint32_t */

#define MPS2_STACK_PAINT 0x5AC4ED11U /* an unused stack word holds this */
#define MPS2_EXIT_FAULT 3U           /* qemu's status after a processor fault */

/* The application: never returns in a run (it ends through semihosting). */
void board_main(void);
/* Interrupt handlers (mps2_tick.c, mps2_uart.c). */
void board_systick(void);
void board_uart_rx(void);

/* The stack: bytes ever used (the painted words overwritten), and its size. */
uint32_t mps2_stack_high_water(void);
uint32_t mps2_stack_size(void);

#endif /* MPS2_BOARD_H */

/* mps2_uart.h - the board's serial line: CMSDK APB UART0. Each received byte
 * goes to the board's handler from the receive interrupt, as it comes (the
 * UART holds one byte; qemu delivers the next as soon as it is read, so a
 * burst must be taken in the interrupt, not queued for the loop); sends wait
 * for the transmitter. */
#ifndef MPS2_UART_H
#define MPS2_UART_H

#include <stddef.h>  /* size_t */
#include <stdint.h>  /* uint8_t, uint32_t */
#include "mps2_regs.h" /* UART_STATE, UART_DATA */

typedef struct {
    uint32_t rx_bytes;
    uint32_t rx_dropped; /* bytes lost: the UART overran */
    uint32_t tx_bytes;
} mps2_uart_stats_t;

/* on_byte runs in the receive interrupt, once per byte. */
void mps2_uart_init(void (*on_byte)(uint8_t byte));
/* Write n bytes, waiting for the transmitter as needed (not from an interrupt). */
void mps2_uart_write(const char *text, size_t n);
const mps2_uart_stats_t *mps2_uart_stats(void);
/* One byte, waiting for the transmitter: inline, for a writer that makes its
 * text as it sends it (the SLCAN port); it counts the bytes in tx_bytes. */
__attribute__((always_inline)) static inline void mps2_uart_put(char c)
{
    while (UART_STATE & UART_STATE_TXFULL) {
    }
    UART_DATA = (uint8_t)c;
}
void mps2_uart_count_tx(uint32_t n);

#endif /* MPS2_UART_H */

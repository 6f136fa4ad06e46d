/* mps2_uart.h - the board's serial line: CMSDK APB UART0, received bytes
 * queued by its interrupt, sent bytes written out as the transmitter frees. */
#ifndef MPS2_UART_H
#define MPS2_UART_H

#include <stdbool.h> /* bool */
#include <stddef.h>  /* size_t */
#include <stdint.h>  /* uint8_t, uint32_t */

#define MPS2_UART_RX_LEN 128U /* bytes; a power of two: the loop drains it between ticks */

typedef struct {
    uint32_t rx_bytes;
    uint32_t rx_dropped; /* bytes lost: the queue was full, or the UART overran */
    uint32_t tx_bytes;
} mps2_uart_stats_t;

void mps2_uart_init(void);
/* The next received byte; false when none is waiting. */
bool mps2_uart_read(uint8_t *byte);
/* True when a received byte is waiting (for the idle loop). */
bool mps2_uart_rx_waiting(void);
/* Write n bytes, waiting for the transmitter as needed. */
void mps2_uart_write(const char *text, size_t n);
const mps2_uart_stats_t *mps2_uart_stats(void);

#endif /* MPS2_UART_H */

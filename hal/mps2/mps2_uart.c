/* mps2_uart.c - CMSDK APB UART0 of the mps2-an385 (see mps2_uart.h). */
#include "mps2_uart.h"
#include "mps2_board.h" /* board_uart_rx */
#include "mps2_regs.h"  /* UART_*, NVIC_ISER0, MPS2_CPU_HZ */

#define UART_BAUD 115200U /* what a real adapter's line would run at; qemu ignores it */

typedef struct {
    void (*on_byte)(uint8_t byte);
    mps2_uart_stats_t stats;
} mps2_uart_t;

static mps2_uart_t uart;

void mps2_uart_init(void (*on_byte)(uint8_t byte))
{
    uart.on_byte = on_byte;
    UART_BAUDDIV = MPS2_CPU_HZ / UART_BAUD;
    UART_CTRL = UART_CTRL_TXEN | UART_CTRL_RXEN | UART_CTRL_RXINTEN;
    NVIC_ISER0 = 1U << UART0_IRQ_RX;
}

void board_uart_rx(void)
{
    UART_INTCLEAR = UART_INT_RX;
    while (UART_STATE & UART_STATE_RXFULL) {
        const uint8_t byte = (uint8_t)UART_DATA;
        uart.stats.rx_bytes++;
        uart.on_byte(byte);
    }
    if (UART_STATE & UART_STATE_RXOVERRUN) {
        UART_STATE = UART_STATE_RXOVERRUN; /* write 1 to clear */
        uart.stats.rx_dropped++;
    }
}

void mps2_uart_write(const char *text, size_t n)
{
    for (size_t i = 0; i < n; i++)
        mps2_uart_put(text[i]);
    uart.stats.tx_bytes += (uint32_t)n;
}

void mps2_uart_count_tx(uint32_t n)
{
    uart.stats.tx_bytes += n;
}

const mps2_uart_stats_t *mps2_uart_stats(void)
{
    return &uart.stats;
}

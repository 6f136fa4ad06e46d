/* mps2_regs.h - the few registers of the mps2-an385 board that the port uses:
 * the Cortex-M3's SysTick and NVIC, and the CMSDK APB UART0 (the board's
 * serial line, qemu's first -serial). Addresses from the AN385 and the ARMv7-M
 * architecture manual. */
#ifndef MPS2_REGS_H
#define MPS2_REGS_H

#include <stdint.h> /* uint32_t */

#define MPS2_REG(addr) (*(volatile uint32_t *)(addr))

/* The processor clock of the AN385: SysTick and the UART run from it. */
#define MPS2_CPU_HZ 25000000U

/* SysTick (ARMv7-M B3.3) */
#define SYST_CSR MPS2_REG(0xE000E010U)
#define SYST_RVR MPS2_REG(0xE000E014U)
#define SYST_CVR MPS2_REG(0xE000E018U)
#define SYST_CSR_ENABLE 0x1U
#define SYST_CSR_TICKINT 0x2U
#define SYST_CSR_CLKSOURCE 0x4U /* the processor clock */
#define SYST_CSR_COUNTFLAG 0x10000U
#define SYST_MAX 0x00FFFFFFU     /* a 24-bit down-counter */

/* NVIC: set-enable of IRQ 0..31 */
#define NVIC_ISER0 MPS2_REG(0xE000E100U)

/* CMSDK APB UART0 and its interrupt (the receive one; transmit is IRQ 1) */
#define UART0_BASE 0x40004000U
#define UART0_IRQ_RX 0U
#define UART_DATA MPS2_REG(UART0_BASE + 0x00U)
#define UART_STATE MPS2_REG(UART0_BASE + 0x04U)
#define UART_CTRL MPS2_REG(UART0_BASE + 0x08U)
#define UART_INTCLEAR MPS2_REG(UART0_BASE + 0x0CU)
#define UART_BAUDDIV MPS2_REG(UART0_BASE + 0x10U)
#define UART_STATE_TXFULL 0x1U
#define UART_STATE_RXFULL 0x2U
#define UART_STATE_RXOVERRUN 0x8U
#define UART_CTRL_TXEN 0x1U
#define UART_CTRL_RXEN 0x2U
#define UART_CTRL_RXINTEN 0x8U
#define UART_INT_RX 0x2U

#endif /* MPS2_REGS_H */

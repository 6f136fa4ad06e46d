/* mps2_semihost.h - ARM semihosting, the board's link to qemu itself: text to
 * qemu's stderr and an exit status for qemu (-semihosting-config enable=on). */
#ifndef MPS2_SEMIHOST_H
#define MPS2_SEMIHOST_H

#include <stdint.h> /* uint32_t */

/* A NUL-terminated string to the debugger's console (qemu: stderr). */
void semihost_write0(const char *text);
/* End the emulation with this exit status (SYS_EXIT_EXTENDED). */
__attribute__((noreturn)) void semihost_exit(uint32_t status);

#endif /* MPS2_SEMIHOST_H */

/* mps2_semihost.c - ARM semihosting calls (see mps2_semihost.h). */
#include "mps2_semihost.h"

#define SYS_WRITE0 0x04U
#define SYS_EXIT_EXTENDED 0x20U
#define ADP_STOPPED_APPLICATION_EXIT 0x20026U

/* The call: operation in r0, its argument in r1, then BKPT 0xAB (Thumb). */
static uint32_t semihost_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void semihost_write0(const char *text)
{
    (void)semihost_call(SYS_WRITE0, text);
}

void semihost_exit(uint32_t status)
{
    const uint32_t block[2] = { ADP_STOPPED_APPLICATION_EXIT, status };
    (void)semihost_call(SYS_EXIT_EXTENDED, block);
    for (;;) /* not reached under qemu */
        __asm__ volatile("wfi");
}

/* mps2.ld - memory map of the board port: qemu's mps2-an385 (Cortex-M3),
 * held to an STM32F103-class part's budget (32 KiB flash, 8 KiB RAM) so that
 * the linker itself refuses an image that would not fit one. The AN385 has
 * 4 MiB at each address; only these windows of it are used. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 32K
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 8K
}

/* The stack: the top of RAM, this much reserved below it (the painted
 * high-water mark, docs/mcu.md, says how much of it a run used). */
STACK_BYTES = 1792;

ENTRY(board_reset)

SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } >FLASH

    .data : {
        _data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        _data_end = .;
    } >RAM AT>FLASH
    _data_load = LOADADDR(.data);

    .bss (NOLOAD) : {
        _bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(8);
        _bss_end = .;
    } >RAM

    .stack (NOLOAD) : {
        _stack_bottom = .;
        . += STACK_BYTES;
        . = ALIGN(8);
        _stack_top = .;
    } >RAM

    /DISCARD/ : { *(.ARM.exidx*) *(.ARM.extab*) *(.comment) }
}

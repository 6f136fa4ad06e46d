# tools/mcu.mk - the firmware on a microcontroller, included from the Makefile.
#   make firmware-arm   build/mcu/tensile-mps2.elf and .bin: firmware/ unmodified,
#                       proto/proto.c, hal/hal_sim.c and hal/slcan.c, with the
#                       board port hal/mps2/ (startup, SysTick, UART, SLCAN
#                       port), for qemu's mps2-an385 (Cortex-M3); docs/mcu.md.
# No C library at all (-nostdlib: the board brings its four mem* functions),
# libgcc for the 64-bit divisions. mps2.ld holds the image to 32 KiB of flash
# and 8 KiB of RAM, so an image that would not fit an STM32F103 fails to link.
MCU_CROSS  ?= arm-none-eabi-
MCU_BUILD  := $(BUILD)/mcu
MCU_ELF    := $(MCU_BUILD)/tensile-mps2.elf
MCU_BIN    := $(MCU_BUILD)/tensile-mps2.bin
MCU_SRC    := $(wildcard hal/mps2/*.c) hal/hal_sim.c hal/slcan.c $(PROTO_SRC) $(FW_SRC)
MCU_OBJ    := $(MCU_SRC:%.c=$(MCU_BUILD)/%.o)
# -fno-tree-loop-distribute-patterns: gcc must not turn the board's own
# memcpy loop back into a call to memcpy.
MCU_CFLAGS := -std=c11 -I. $(WARN) -Os -g -mcpu=cortex-m3 -mthumb -ffreestanding \
              -ffunction-sections -fdata-sections -fno-tree-loop-distribute-patterns \
              -DCAN_FRAME_FREESTANDING -MMD -MP
MCU_LDFLAGS := -mcpu=cortex-m3 -mthumb -nostdlib -T hal/mps2/mps2.ld -Wl,--gc-sections \
               -Wl,-Map=$(MCU_BUILD)/tensile-mps2.map

.PHONY: firmware-arm
firmware-arm: $(MCU_ELF) $(MCU_BIN)
	@$(MCU_CROSS)size $(MCU_ELF)

$(MCU_BUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(MCU_CROSS)gcc $(MCU_CFLAGS) -c $< -o $@
$(MCU_ELF): $(MCU_OBJ) hal/mps2/mps2.ld
	$(MCU_CROSS)gcc $(MCU_LDFLAGS) -o $@ $(MCU_OBJ) -lgcc
$(MCU_BIN): $(MCU_ELF)
	$(MCU_CROSS)objcopy -O binary $< $@

# mcu_common.sh - sourced by the tests of the emulated board (tests/mcu/):
# skip (exit 77) with the reason where the toolchain or qemu is missing,
# else build the board's image (make firmware-arm) into $ELF.
# shellcheck shell=sh
for tool in arm-none-eabi-gcc qemu-system-arm; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "SKIP: $tool not installed (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm; TENSILE_DEPS=all tools/deps.sh)"
        exit 77
    fi
done
if ! make -s firmware-arm >/dev/null; then
    echo "FAIL: make firmware-arm"
    exit 1
fi
ELF=build/mcu/tensile-mps2.elf

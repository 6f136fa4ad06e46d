#!/bin/sh
# bench_mcu.sh - the firmware on the Cortex-M3 board (make firmware-arm,
# docs/mcu.md), `bench: NAME VALUE UNIT` lines for tools/bench.sh:
#   mcu_flash_bytes, mcu_ram_bytes   arm-none-eabi-size of the linked ELF:
#                                    text + data, and data + bss (the 1.75 KiB
#                                    stack is a bss section of its own);
#   mcu_stack_high_water_bytes       the painted stack's high-water mark
#                                    after a whole elastic test in lockstep;
#   mcu_instructions_per_tick*       from that run's instruction count
#                                    (-icount shift=0): mean, mean without
#                                    the SLCAN text of the frames, worst tick;
#   mcu_lockstep_realtime_factor     machine s per wall s of that run.
set -u
if ! command -v arm-none-eabi-gcc >/dev/null 2>&1; then
    echo "bench: SKIP mcu: arm-none-eabi-gcc not installed (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)"
    exit 0
fi
make -s firmware-arm >/dev/null || { echo "bench: FAILED make firmware-arm"; exit 0; }
elf=build/mcu/tensile-mps2.elf
arm-none-eabi-size "$elf" | awk 'NR == 2 {
    printf "bench: mcu_flash_bytes %d bytes\nbench: mcu_ram_bytes %d bytes\n", $1 + $2, $2 + $3 }'
if ! command -v qemu-system-arm >/dev/null 2>&1; then
    echo "bench: SKIP mcu run: qemu-system-arm not installed"
    exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if ! build/tensile run --no-plot --specimen elastic --controller qemu --out "$tmp/run" >"$tmp/out" 2>&1; then
    echo "bench: FAILED tensile run --controller qemu"; exit 0
fi
awk '
/^mcu: stack_high_water_bytes / { print "bench: mcu_stack_high_water_bytes", $3, "bytes" }
/^mcu: instructions_per_tick_mean / { print "bench: mcu_instructions_per_tick", $3, "instructions" }
/^mcu: instructions_per_tick_mean_without_slcan / { print "bench: mcu_instructions_per_tick_without_slcan", $3, "instructions" }
/^mcu: instructions_per_tick_worst / { w = $0; sub(/^mcu: instructions_per_tick_worst [0-9]* /, "", w)
    print "bench: mcu_instructions_per_tick_worst", $3, "instructions"; print "bench: INFO mcu worst tick", w }
/^mcu: realtime_factor / { print "bench: mcu_lockstep_realtime_factor", $3, "machine_s_per_wall_s" }' "$tmp/out"

#!/bin/sh
# check_firmware.sh - prove, not promise, that firmware/ has no floating point,
# no heap and no hosted I/O.
#  1. Every object was compiled with gcc -mgeneral-regs-only (see the Makefile):
#     float or double code does not compile at all.
#  2. No object refers to the heap, stdio, or a soft-float helper (nm -u).
#  3. The same sources compile for a Cortex-M4F with -mgeneral-regs-only and
#     -ffreestanding (no hosted C library, 32-bit pointers), and those objects
#     pass the same symbol check. Skipped with a message if the cross compiler
#     is missing (.ci/run installs it).
set -eu
forbidden='^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|printf|fprintf|sprintf|snprintf|puts|fopen|fwrite|fread|exit|abort|time|clock_gettime|__(add|sub|mul|div|neg|fix|fixuns|float|floatun|extend|trunc|cmp|eq|ne|lt|le|gt|ge|un)[sdtx]f[0-9]*|__aeabi_[df].*|__aeabi_[il]2[df]|__aeabi_ui2[df]|__aeabi_ul2[df])$'
check_syms() {
    label=$1; shift
    bad=$(for o in "$@"; do ${NM:-nm} -u "$o" | awk -v o="$o" '{print o": "$NF}'; done | grep -E ": $(echo "$forbidden" | sed 's/^\^//')" || true)
    if [ -n "$bad" ]; then
        echo "check-firmware: $label objects use forbidden symbols:"; echo "$bad"; exit 1
    fi
    echo "check-firmware: $label: $# objects, no heap, no stdio, no float helpers"
}
[ $# -gt 0 ] || { echo "check-firmware: no objects given"; exit 1; }
check_syms "host (gcc -mgeneral-regs-only)" "$@"
if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
    out=build/arm
    mkdir -p "$out"
    objs=""
    for c in proto/proto.c firmware/*.c; do
        o="$out/$(basename "$c" .c).o"
        arm-none-eabi-gcc -std=c11 -I. -Wall -Wextra -Werror -O2 -mcpu=cortex-m4 -mthumb \
            -mfloat-abi=hard -mfpu=fpv4-sp-d16 -mgeneral-regs-only -ffreestanding \
            -DCAN_FRAME_FREESTANDING -c "$c" -o "$o"
        objs="$objs $o"
    done
    # shellcheck disable=SC2086
    NM=arm-none-eabi-nm check_syms "Cortex-M4F (arm-none-eabi-gcc -mgeneral-regs-only)" $objs
    # shellcheck disable=SC2086
    arm-none-eabi-size -t $objs | tail -1 | awk '{printf "check-firmware: Cortex-M4F text %d B, data %d B, bss %d B\n", $1, $2, $3}'
else
    echo "check-firmware: SKIP Cortex-M build: arm-none-eabi-gcc not installed (apt-get install gcc-arm-none-eabi)"
fi

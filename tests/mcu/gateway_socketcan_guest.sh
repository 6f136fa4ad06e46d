#!/bin/bash
# gateway_socketcan_guest.sh - run inside the User-Mode-Linux guest (vcan0 up)
# by test_mcu_gateway_socketcan.sh: the paced board under qemu, tensile
# gateway onto socketcan:vcan0, and can-utils on the other side: candump sees
# the board's heartbeat and SYNCs, cansend's SDO upload of speed_mm_per_min
# (0x2001) is answered with its default, 5000 um/min.
set -u
cd "$(dirname "$0")/../.." || exit 1
d=$(mktemp -d)
qemu-system-arm -M mps2-an385 -display none -monitor none -serial "unix:$d/board.sock,server=on,wait=off" \
    -semihosting-config enable=on,target=native -kernel build/mcu/tensile-mps2.elf >"$d/qemu.txt" 2>&1 </dev/null &
qemu=$!
build/tensile gateway --serial "unix:$d/board.sock" --bus socketcan:vcan0 --rate 100 --duration 4 >"$d/gateway.txt" 2>&1 &
gateway=$!
sleep 1
candump -L -T 2500 vcan0 >"$d/dump.txt" &
dump=$!
sleep 0.5
cansend vcan0 601#4001200000000000
wait $dump
wait $gateway
kill $qemu 2>/dev/null
wait $qemu 2>/dev/null
sed 's/^/  /' "$d/gateway.txt" | grep -E 'gateway: (bus|frames)|mcu: (ticks|tick_rate|slcan_rejected)'
fails=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi; }
check "candump sees the board's heartbeat on vcan0 ($(grep -c ' 701#' "$d/dump.txt"))" grep -q ' 701#05$' "$d/dump.txt"
check "and its SYNCs ($(grep -c ' 080#' "$d/dump.txt") in 2.5 s at 100 Hz)" [ "$(grep -c ' 080#' "$d/dump.txt")" -gt 20 ]
check "cansend's SDO upload of 0x2001 answered with 5000 um/min" grep -q ' 581#4301200088130000$' "$d/dump.txt"
rm -rf "$d"
exit $fails

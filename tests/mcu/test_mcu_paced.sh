#!/bin/sh
# test_mcu_paced.sh - the hardware-in-the-loop rehearsal with the controller as
# target code: the emulated board ticking on its SysTick (qemu on the wall
# clock, no -icount), its UART onto the python-can compatible UDP bus through
# tensile gateway, against tensile plant and tensile console, in a private
# network namespace. The test completes with the lockstep run's results
# (within the load cell's noise: tests/interop/compare_results.sh), and the
# board reports its tick lateness and missed ticks as tensile firmware does.
# At 100 ticks per second of wall time (gateway --rate 100; MCU_PACED_RATE):
# qemu's UART takes one byte per turn of its main loop, some 10 to 20 kB/s
# here, and at 1 kHz the plant's SENSOR frames alone are 22 kB/s; at 200 Hz
# and more this shared machine's stalls leave the position loop samples late
# enough to trip the stall check now and then (docs/mcu.md). 20 mm/min: the
# test is 4 s of machine time, 41 s of wall time.
set -u
cd "$(dirname "$0")/../.." || exit 1
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "SKIP under make SAN=1: paced on the wall clock, and the sanitizers' slowdown is not the machine's"
    exit 77
fi
. tests/mcu/mcu_common.sh
T=${TENSILE:-build/tensile}
unshare --net -- true 2>/dev/null || { echo "SKIP: no network namespace (needs root)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi; }
opts="--specimen elastic --set load_cell_capacity_n=100 --set speed_mm_per_min=20"
rate=${MCU_PACED_RATE:-100}
# shellcheck disable=SC2086
"$T" run --quiet --no-plot --out "$tmp/lockstep" $opts
# shellcheck disable=SC2086
PLANT_RATE=$rate GATEWAY_OPTS="--rate $rate" tests/interop/netns.sh tests/mcu/paced_nodes.sh "$T" "$ELF" udp "$tmp/paced" $opts
rc=$?
[ $rc -eq 77 ] && exit 77
grep -E '^(gateway: frames|mcu: (tick|missed|sensor_late|ticks))' "$tmp/paced/gateway.txt" | sed 's/^/  /'
check "the board, paced at $rate Hz, completes the test over udp (exit $rc)" [ $rc -eq 0 ]
[ $rc -eq 0 ] || { echo "  the console said:"; grep -i 'not completed' "$tmp/paced/console.txt" | sed 's/^/    /'; }
# The toe offset within 3 %: at 20 mm/min its window holds a quarter of the
# samples it has at 5 mm/min, and a paced run's late samples move it by some
# 0.3 um (1.25 % seen); every other result within the default 1 %.
check "with the lockstep run's results" tests/interop/compare_results.sh "$tmp/lockstep/results.csv" "$tmp/paced/results.csv" toe_offset=0.03
for f in tick_lateness_p50 tick_lateness_p99 tick_lateness_max; do
    check "the board reports $f" grep -q "^mcu: $f [0-9]* us" "$tmp/paced/gateway.txt"
done
check "and its missed ticks" grep -q "^mcu: missed_ticks [0-9]" "$tmp/paced/gateway.txt"
check "and its sensor samples late" grep -q "^mcu: sensor_late [0-9]" "$tmp/paced/gateway.txt"
check "no SLCAN line rejected on a clean line" sh -c "grep -q '^mcu: slcan_rejected 0$' '$tmp/paced/gateway.txt' && grep -q '^gateway: slcan_rejected 0 ' '$tmp/paced/gateway.txt'"
[ $fails -eq 0 ]

#!/bin/sh
# test_nodes_udp.sh - a whole test as three processes (plant, firmware paced at
# 1 kHz on the wall clock, console) over the python-can compatible UDP bus,
# in a private network namespace, gives the lockstep run's results (within
# the load cell's noise); frames lost on the bus (the console stopped for a
# moment) are reported by the sequence counters and the port's overruns; and
# python-can's CanutilsLogReader reads the console's can.log.
# Takes about 12 s (real time). Skips (77) without a network namespace.
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_nodes_udp: SKIP under make SAN=1: paced on the wall clock (or in a UML guest), and the sanitizers' slowdown is not the machine's"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
[ -x "$T" ] || { echo "test_nodes_udp: $T not built (make)"; exit 1; }
unshare --net -- true 2>/dev/null || { echo "test_nodes_udp: SKIP: no network namespace (needs root)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The sensor timeout is the separate processes' default (100 ms, so a loaded
# machine's stalls are seen, not faults: docs/transports.md). A 100 N load
# cell: the 11 N peak inside its verified range, so every result repeats from
# run to run far better than the 1 % compared (a 10 kN cell leaves the small
# results, toe and chord modulus, to the noise).
opts="--specimen elastic --set load_cell_capacity_n=100"
fail=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi; }

# shellcheck disable=SC2086
"$T" run --quiet --no-plot --out "$tmp/lockstep" $opts
check "lockstep reference run" [ -s "$tmp/lockstep/results.csv" ]
# 4 s into the run the console stops for 0.3 s (under 256 samples: the 8-bit
# telemetry counter would wrap on a longer loss): its socket's buffer fills and
# the kernel drops frames, which it must report (overruns and, by the
# telemetry sequence counter, samples lost) without losing the results.
( i=0; while [ ! -s "$tmp/udp/pids" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  sleep 4; c=$(cut -d' ' -f3 "$tmp/udp/pids"); kill -STOP "$c"; sleep 0.3; kill -CONT "$c" ) &
poke=$!
# shellcheck disable=SC2086
tests/interop/netns.sh tests/interop/nodes.sh "$T" udp "$tmp/udp" -- $opts
rc=$?
wait $poke
[ $rc -eq 77 ] && exit 77
check "three processes over udp complete the test (exit $rc)" [ $rc -eq 0 ]
for n in plant firmware console; do sed 's/^/  /' "$tmp/udp/$n.txt"; done
check "results match the lockstep run" tests/interop/compare_results.sh "$tmp/lockstep/results.csv" "$tmp/udp/results.csv"
check "firmware reports lateness, missed ticks and sensor latency" \
    grep -q "firmware: tick_lateness_p99 .* us" "$tmp/udp/firmware.txt"
check "firmware reports sensor sequence gaps" grep -q "firmware: sensor_seq_gaps " "$tmp/udp/firmware.txt"
check "console reports the telemetry it lost while stopped, by sequence counter" \
    grep -q "console: telemetry_lost [1-9][0-9]* samples" "$tmp/udp/console.txt"
check "and its port the frames the kernel dropped" grep -q "console: rx_overruns [1-9]" "$tmp/udp/console.txt"
check "the firmware and the plant lost nothing" sh -c "grep -q 'firmware: sensor_seq_gaps 0 ' '$tmp/udp/firmware.txt' && grep -q 'plant: drive_seq_gaps 0' '$tmp/udp/plant.txt'"
check "plant reports drive command gaps" grep -q "plant: drive_seq_gaps " "$tmp/udp/plant.txt"
check "no malformed datagram on a clean bus" sh -c "! grep -q 'rx_malformed [1-9]' '$tmp/udp/'*.txt"
# The plant switched on 3 s after the controller and the console (longer than
# the console's lockstep wait of 2 s): the console, the same node as in
# lockstep, configures the controller, waits for STATUS to report the plant
# (PEER_OK) and then runs the test.
# This console also draws the report page (the others run --no-plot).
CONSOLE_OPTS=" " PLANT_LATE_S=3 tests/interop/netns.sh tests/interop/nodes.sh "$T" udp "$tmp/late" -- $opts
rc=$?
check "the plant started 3 s late: the console waits and completes the test (exit $rc)" [ $rc -eq 0 ]
[ $rc -eq 0 ] || sed 's/^/  /' "$tmp/late/console.txt"
check "  with the lockstep run's results" tests/interop/compare_results.sh "$tmp/lockstep/results.csv" "$tmp/late/results.csv"
if command -v gnuplot >/dev/null 2>&1 && gnuplot -e 'set terminal pdfcairo' 2>/dev/null; then
    check "  and its report page: report.pdf and plot.png" sh -c "[ -s '$tmp/late/report.pdf' ] && [ -s '$tmp/late/plot.png' ]"
else
    echo "skip: gnuplot with cairo not installed (the console's report page)"
fi
PY=${TENSILE_PYTHON:-/usr/bin/python3}
if "$PY" -c 'import can' 2>/dev/null; then
    check "python-can's CanutilsLogReader reads the console's can.log" "$PY" -c "
import can, sys
n = sum(1 for _ in can.CanutilsLogReader(sys.argv[1]))
lines = sum(1 for _ in open(sys.argv[1]))
print('  CanutilsLogReader:', n, 'frames of', lines, 'lines')
sys.exit(0 if n == lines and n > 30000 else 1)" "$tmp/udp/can.log"
else
    echo "skip: python3-can not installed (CanutilsLogReader check)"
fi
exit $fail

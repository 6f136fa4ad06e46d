#!/bin/sh
# test_nodes_socketcan_uml.sh - a whole test as three processes on real
# SocketCAN (vcan0 in a User-Mode-Linux guest) gives the lockstep run's
# results; can-utils' canplayer replays the lockstep can.log onto vcan0 and
# candump sees the same frames. The guest has one slow CPU, so the firmware
# runs stepped (each tick follows the plant's SENSOR frame) at normal priority,
# and the plant is told so (--stepped: its probe informs, it does not refuse).
# The specimen is the default one, the DEM, with every setting at its default
# (the guest steps it about 6x slower than the host, ~1.3 ms a tick; 10 mm/min
# would save a third of the time, but there the lockstep run's own elongation
# at peak and yield move by 1-4 % with its start, against 0.2-0.3 % at 5).
# About 50 s on a loaded 2-core host (the elastic test took 25-60 s). Skips
# (77) where no guest can run.
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_nodes_socketcan_uml: SKIP under make SAN=1: paced on the wall clock (or in a UML guest), and the sanitizers' slowdown is not the machine's"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
[ -x "$T" ] || { echo "test_nodes_socketcan_uml: $T not built (make)"; exit 1; }
tools/uml/run.sh --check >/dev/null || { tools/uml/run.sh --check; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
opts="--specimen dem"
fail=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi; }

# shellcheck disable=SC2086
"$T" run --quiet --no-plot --out "$tmp/lockstep" $opts
check "lockstep reference run" [ -s "$tmp/lockstep/results.csv" ]
head -n 1500 "$tmp/lockstep/can.log" > "$tmp/replay.log"

# In the guest: its own tmpfs for the outputs (hostfs writes stall the guest).
cat > "$tmp/guest.sh" <<GUEST
o=/dev/shm/nodes
# Every socket's receive queue 8 MB (the guest's own setting): on the guest's
# one CPU the plant's DEM steps can keep the console off it for long enough
# to overflow the default queue (39 frames dropped once, seen as lost telemetry).
echo 8388608 > /proc/sys/net/core/rmem_max
echo 8388608 > /proc/sys/net/core/rmem_default
PLANT_OPTS="--no-realtime --stepped" tests/interop/nodes.sh "$T" socketcan:vcan0 \$o --stepped --no-realtime -- $opts
echo \$? > \$o/rc
if command -v candump >/dev/null && command -v canplayer >/dev/null; then
    # a big receive buffer (the guest's limit was raised above): the guest's
    # one CPU may let candump fall behind the player; it ends when it has
    # every frame (-n), or is stopped 10 s after the player (it lost some):
    # a fixed wait killed it with frames still queued on a busy host
    candump -n $(wc -l < "$tmp/replay.log") -r 4000000 -L vcan0 > /dev/shm/dump.log &
    dump=\$!
    sleep 0.5
    canplayer -g 2 -I "$tmp/replay.log" vcan0=vcan0
    i=0
    while kill -0 \$dump 2>/dev/null && [ \$i -lt 100 ]; do sleep 0.1; i=\$((i + 1)); done
    kill \$dump 2>/dev/null
    wait \$dump 2>/dev/null
fi
# to the host only now: hostfs writes stall the whole guest, the replay too
cp -r \$o "$tmp/sc"
[ -f /dev/shm/dump.log ] && cp /dev/shm/dump.log "$tmp/dump.log"
GUEST
tools/uml/run.sh -t 120 -- sh "$tmp/guest.sh"
rc=$?
[ $rc -eq 77 ] && exit 77
check "guest ran" [ $rc -eq 0 ]
check "three processes over socketcan:vcan0 complete the test" [ "$(cat "$tmp/sc/rc" 2>/dev/null)" = 0 ]
for n in plant firmware console; do [ -f "$tmp/sc/$n.txt" ] && sed 's/^/  /' "$tmp/sc/$n.txt"; done
# the DEM's noise-sensitive results as in tests/interop/test_nodes_udp_dem.sh
check "results match the lockstep run" tests/interop/compare_results.sh "$tmp/lockstep/results.csv" "$tmp/sc/results.csv" \
    0.01 force_at_break=1 toe_offset=0.10 modulus=0.02 modulus_chord=0.02 modulus_regression=0.02
check "the plant timed its step and kept count of it" sh -c "grep -q '^plant: probe_verdict ' '$tmp/sc/plant.txt' &&
    grep -q '^plant: step_time_p99 [0-9]* us' '$tmp/sc/plant.txt'"
check "firmware reports the bus state" grep -q "firmware: bus_state error-active" "$tmp/sc/firmware.txt"
check "console lost no telemetry" grep -q "console: telemetry_lost 0 " "$tmp/sc/console.txt"
if [ -f "$tmp/dump.log" ]; then
    # candump -L writes the same line format; compare id#data, not times
    cut -d' ' -f3 "$tmp/replay.log" > "$tmp/want"
    cut -d' ' -f3 "$tmp/dump.log" > "$tmp/got"
    echo "  canplayer replayed $(wc -l < "$tmp/want") frames, candump saw $(wc -l < "$tmp/got")"
    check "canplayer replays the lockstep can.log onto vcan0, candump sees it whole" cmp -s "$tmp/want" "$tmp/got"
else
    echo "skip: can-utils not installed (canplayer replay)"
fi
exit $fail

#!/bin/sh
# test_python_console.sh - python-can, with the project's DBC alone, is the
# operator: in a private network namespace the firmware (paced, 1 kHz) and the
# plant run as processes on the UDP bus; tests/interop/dbc_console.py starts
# the test with a HOST_CMD it encoded from the DBC (the project receives what
# python-can sends) and decodes the telemetry and results (python-can receives
# what the project sends). Its peak force is the lockstep run's within 1 %.
# Before START it also downloads one parameter by SDO, laid out by the DBC.
# About 12 s. Skips (77) without python3-can or a network namespace.
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_python_console: SKIP under make SAN=1: paced on the wall clock (or in a UML guest), and the sanitizers' slowdown is not the machine's"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
PY=${TENSILE_PYTHON:-/usr/bin/python3}
[ -x "$T" ] || { echo "test_python_console: $T not built (make)"; exit 1; }
"$PY" -c 'import can, msgpack' 2>/dev/null ||
    { echo "test_python_console: SKIP: python3-can / python3-msgpack not installed"; exit 77; }
unshare --net -- true 2>/dev/null || { echo "test_python_console: SKIP: no network namespace (needs root)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$T" run --quiet --no-plot --specimen elastic --out "$tmp/lockstep" || exit 1
peak=$(awk -F, '$1 == "peak_force" {print $2}' "$tmp/lockstep/results.csv")
cat > "$tmp/inside.sh" <<INSIDE
"$T" plant --bus udp --idle-exit 1 --specimen elastic > "$tmp/plant.txt" 2>&1 &
plant=\$!
sleep 0.3
"$T" firmware --bus udp > "$tmp/firmware.txt" 2>&1 &
firmware=\$!
"$PY" tests/interop/dbc_console.py docs/tensile.dbc 239.74.163.2 "$peak"
rc=\$?
kill -TERM \$firmware; wait \$firmware; wait \$plant
exit \$rc
INSIDE
tests/interop/netns.sh sh "$tmp/inside.sh"
rc=$?
grep -E "tick_lateness|missed|sensor_latency_p99|state|fault|rx_malformed" "$tmp/firmware.txt" | sed 's/^/  /'
[ $rc -eq 0 ] && echo "ok: python-can + DBC ran a whole test (lockstep peak $peak N)" || echo "FAIL: python-can + DBC console (exit $rc)"
exit $rc

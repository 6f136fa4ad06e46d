#!/bin/sh
# test_host_gone.sh - the operator's PC dies mid-test: three processes over UDP
# in a private network namespace, the console killed (SIGKILL: no goodbye) 3 s
# into the pull. The controller, which has heard the console's heartbeat,
# must stop the crosshead within its consumer time (host_timeout_ms, 500 ms)
# with EMCY 0xFF03 (host_lost) and stay in FAULT; the plant then reports its
# crosshead at rest. The same row in lockstep: tests/integration/test_run.c.
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_host_gone: SKIP under make SAN=1: paced on the wall clock"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
[ -x "$T" ] || { echo "test_host_gone: $T not built (make)"; exit 1; }
unshare --net -- true 2>/dev/null || { echo "test_host_gone: SKIP: no network namespace (needs root)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi; }

# 3 s after the console started (configured, started, pulling), kill it.
( i=0; while [ ! -s "$tmp/run/pids" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  sleep 3; kill -KILL "$(cut -d' ' -f3 "$tmp/run/pids")" ) &
poke=$!
FIRMWARE_LINGER_S=1.5 tests/interop/netns.sh tests/interop/nodes.sh "$T" udp "$tmp/run" -- --specimen elastic
rc=$?
wait $poke
[ $rc -eq 77 ] && exit 77
for n in plant firmware; do sed 's/^/  /' "$tmp/run/$n.txt"; done
check "the console died by SIGKILL (exit $rc)" [ $rc -eq 137 ]
check "the controller stopped the test: FAULT, host_lost" \
    sh -c "grep -q 'firmware: state fault' '$tmp/run/firmware.txt' && grep -q 'firmware: fault host_lost' '$tmp/run/firmware.txt'"
check "the plant's crosshead at rest, its drive disabled" \
    sh -c "grep -q 'plant: crosshead_velocity 0.000000 mm/s' '$tmp/run/plant.txt' && grep -q 'plant: drive_enabled 0' '$tmp/run/plant.txt'"
check "the console's part files are what it left (no whole file claimed)" [ ! -e "$tmp/run/results.csv" ]
exit $fail

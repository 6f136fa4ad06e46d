#!/bin/sh
# test_controller_gone.sh - the controller dies mid-test (SIGKILL: no last
# command), three processes over UDP in a private network namespace. The
# machine does not stop with it: the plant steps on by itself once SYNCs have
# been missing for 20 ticks, so the drive's watchdog (3 ms without a command)
# disables the drive and the crosshead comes to rest, which the plant reports
# at exit; the console gives up on a silent bus with a reason. The lockstep
# row of the same fault: tests/integration/test_run.c (controller reset).
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_controller_gone: SKIP under make SAN=1: paced on the wall clock"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
[ -x "$T" ] || { echo "test_controller_gone: $T not built (make)"; exit 1; }
unshare --net -- true 2>/dev/null || { echo "test_controller_gone: SKIP: no network namespace (needs root)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi; }

( i=0; while [ ! -s "$tmp/run/pids" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  sleep 3; kill -KILL "$(cut -d' ' -f2 "$tmp/run/pids")" ) &
poke=$!
CONSOLE_OPTS="--no-plot --wait 2" tests/interop/netns.sh tests/interop/nodes.sh "$T" udp "$tmp/run" -- --specimen elastic
rc=$?
wait $poke
[ $rc -eq 77 ] && exit 77
grep -E "crosshead|drive_enabled|ticks_without_sync|drive_cmds" "$tmp/run/plant.txt" | sed 's/^/  /'
tail -n 2 "$tmp/run/console.txt" | sed 's/^/  /'
check "the console ends with a reason, not a crash (exit $rc)" [ $rc -eq 1 ]
check "the plant stepped on by itself once its controller was silent" \
    grep -q "plant: ticks_without_sync [1-9]" "$tmp/run/plant.txt"
check "the drive's watchdog stopped the crosshead: at rest, drive disabled" \
    sh -c "grep -q 'plant: crosshead_velocity 0.000000 mm/s' '$tmp/run/plant.txt' && grep -q 'plant: drive_enabled 0' '$tmp/run/plant.txt'"
exit $fail

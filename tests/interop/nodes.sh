#!/bin/sh
# nodes.sh - one whole test as three processes on one bus: plant, firmware, console.
#   tests/interop/nodes.sh TENSILE BUS OUTDIR [FIRMWARE-OPTION]... -- [TEST-OPTION]...
# TEST-OPTIONs (--seed, --specimen, --set) go to the plant and the console
# alike; $PLANT_OPTS to the plant alone. The console's files land in OUTDIR,
# each node's report in OUTDIR/{plant,firmware,console}.txt. Exit status: the console's.
# With $PLANT_LATE_S the plant starts that many seconds after the others (the
# console must wait for it, as an operator's PC waits for a machine switched
# on late). With $FIRMWARE_LINGER_S the firmware outlives the console so long.
set -u
[ $# -ge 3 ] || { echo "usage: $0 TENSILE BUS OUTDIR [FIRMWARE-OPTION]... -- [TEST-OPTION]..." >&2; exit 2; }
tensile=$1 bus=$2 out=$3
shift 3
fw_opts=""
while [ $# -gt 0 ] && [ "$1" != "--" ]; do fw_opts="$fw_opts $1"; shift; done
[ $# -gt 0 ] && shift
mkdir -p "$out"
start_plant() {
    # shellcheck disable=SC2086
    "$tensile" plant --bus "$bus" --idle-exit 1 ${PLANT_OPTS:-} "$@" > "$out/plant.txt" 2>&1 &
    plant=$!
}
if [ -z "${PLANT_LATE_S:-}" ]; then
    start_plant "$@"
    sleep 0.3 # the plant has joined the bus before the first SYNC
fi
# shellcheck disable=SC2086
"$tensile" firmware --bus "$bus" $fw_opts > "$out/firmware.txt" 2>&1 &
firmware=$!
"$tensile" console --bus "$bus" --out "$out" --quiet ${CONSOLE_OPTS:---no-plot} "$@" > "$out/console.txt" 2>&1 &
console=$!
if [ -n "${PLANT_LATE_S:-}" ]; then
    sleep "$PLANT_LATE_S"
    start_plant "$@"
fi
echo "$plant $firmware $console" > "$out/pids" # plant firmware console, for a test to poke
wait "$console"
rc=$?
# With $FIRMWARE_LINGER_S the firmware runs on that long after the console
# ended (a test of what it does when its console is gone).
[ -n "${FIRMWARE_LINGER_S:-}" ] && sleep "$FIRMWARE_LINGER_S"
kill -TERM "$firmware" 2>/dev/null
wait "$firmware"
# The plant leaves by itself 1 s after the last SYNC (--idle-exit 1); one that
# never heard a SYNC (the firmware did not start) waits for one forever, as a
# machine waits for its controller: stop it after a while.
( sleep 5; kill -TERM "$plant" 2>/dev/null ) &
stopper=$!
wait "$plant"
kill "$stopper" 2>/dev/null
exit $rc

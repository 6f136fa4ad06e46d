#!/bin/sh
# soak_udp.sh - back-to-back tests as three processes over UDP, in a private
# network namespace, with random fault plans and random frame loss.
#   tests/soak/soak_udp.sh TENSILE SECONDS [SEED]
# Each test: a plant with a random plan (a plant fault at a random moment, or
# none), the firmware paced at 1 kHz (kept from test to test while the tests
# end well; a new one after a fault, as an operator power-cycles a faulted
# controller), a console; every node drops a random 0..2.9 % of the good
# frames it receives (--rx-loss: a kernel may have no netem). Checked per test:
# the console ends with 0 (completed, with results) or 1 (a fault or a
# refusal, with a reason), never by a signal; the plant leaves by itself; the
# files are whole. Memory: every process's resident set is sampled each second;
# the growth of any one within its life (from its first second on) must stay
# under 1 MB. Prints `soak: NAME VALUE UNIT` lines; exits 1 at a broken rule.
# Runs itself inside the namespace (tests/interop/netns.sh); not in make test.
set -u
[ $# -ge 2 ] || { echo "usage: $0 TENSILE SECONDS [SEED]" >&2; exit 2; }
T=$1 seconds=$2 seed=${3:-1}
cd "$(dirname "$0")/../.." || exit 1
if [ "${SOAK_IN_NETNS:-}" != 1 ]; then
    SOAK_IN_NETNS=1 exec tests/interop/netns.sh sh "$0" "$@"
fi
tmp=$(mktemp -d)
trap 'kill $fw $plant $sampler 2>/dev/null; rm -rf "$tmp"' EXIT
trap 'exit 143' INT TERM HUP # so that the EXIT trap stops the nodes too
fw="" plant="" sampler=""
# A small random generator of our own (the shell's $RANDOM is not POSIX): a
# 31-bit LCG from the seed; `draw N` leaves a number below N in $r (no
# subshell, which would lose the state).
state=$seed
draw() { state=$(( (state * 1103515245 + 12345) % 2147483648 )); r=$(( (state / 65536) % $1 )); }
loss_pct() { draw 3; a=$r; draw 10; loss="$a.$r"; }

start_firmware() {
    loss_pct
    "$T" firmware --bus udp --rx-loss "$loss" > "$tmp/firmware.$1.txt" 2>&1 &
    fw=$!
    fw_log="$tmp/firmware.$1.txt"
}
# The sampler: every second, "pid kB" for each of our processes.
( while :; do
      for p in $(pgrep -f "$T (firmware|plant|console)"); do
          kb=$(awk '/^VmRSS:/ { print $2 }' "/proc/$p/status" 2>/dev/null)
          [ -n "$kb" ] && echo "$p $kb"
      done
      sleep 1
  done ) > "$tmp/rss" &
sampler=$!

plant_faults="fault_estop_at_s fault_jam_at_s fault_heartbeat_stop_at_s fault_sensor_stop_at_s fault_force_spike_at_s fault_drive_at_s fault_adc_saturate_at_s fault_adc_open_at_s fault_encoder_stuck_at_s fault_sensor_corrupt_at_s"
nfaults=$(echo $plant_faults | wc -w)
t0=$(date +%s)
n=0 completed=0 faulted=0 firmwares=1
start_firmware 1
while [ $(( $(date +%s) - t0 )) -lt "$seconds" ]; do
    n=$((n + 1))
    draw $((nfaults * 2)); k=$r
    plan="--specimen elastic --seed $n"
    if [ "$k" -lt "$nfaults" ]; then
        key=$(echo $plant_faults | cut -d' ' -f$((k + 1)))
        draw 8000; at=$((r + 500))
        plan="$plan --set $key=$((at / 1000)).$(printf '%03d' $((at % 1000)))"
    fi
    loss_pct
    out="$tmp/t$n"
    # shellcheck disable=SC2086
    "$T" plant --bus udp --idle-exit 1 --rx-loss "$loss" $plan > "$tmp/plant.$n.txt" 2>&1 &
    plant=$!
    sleep 0.3
    # shellcheck disable=SC2086
    "$T" console --bus udp --rx-loss "$loss" --no-plot --out "$out" --quiet $plan > "$tmp/console.$n.txt" 2>&1
    rc=$?
    # the plant leaves 1 s after the last SYNC; a firmware that died leaves it waiting
    ( sleep 5; kill -TERM "$plant" 2>/dev/null ) & stopper=$!
    wait "$plant"; prc=$?
    kill "$stopper" 2>/dev/null
    echo "soak: udp test $n: ${plan#--specimen elastic }, loss $loss %: console exit $rc, plant exit $prc"
    case $rc in
    0) completed=$((completed + 1))
       [ -s "$out/results.csv" ] && grep -q '^peak_force,' "$out/results.csv" ||
           { echo "soak: FAILED: test $n completed without its results"; exit 1; } ;;
    1) faulted=$((faulted + 1))
       [ -s "$out/report.txt" ] || { echo "soak: FAILED: test $n failed without its report"; exit 1; } ;;
    *) echo "soak: FAILED: test $n: console exit $rc"; sed 's/^/  /' "$tmp/console.$n.txt"; exit 1 ;;
    esac
    [ $prc -eq 0 ] || { echo "soak: FAILED: test $n: plant exit $prc"; sed 's/^/  /' "$tmp/plant.$n.txt"; exit 1; }
    kill -0 "$fw" 2>/dev/null || { echo "soak: FAILED: the firmware died"; cat "$fw_log"; exit 1; }
    if [ $rc -ne 0 ]; then # a faulted controller is power-cycled
        kill -TERM "$fw"; wait "$fw"
        frc=$?
        [ $frc -eq 0 ] || [ $frc -eq 143 ] || { echo "soak: FAILED: firmware exit $frc"; exit 1; }
        firmwares=$((firmwares + 1))
        start_firmware $firmwares
        sleep 0.2
    fi
done
kill -TERM "$fw" 2>/dev/null; wait "$fw" 2>/dev/null
kill "$sampler" 2>/dev/null
echo "soak: udp_tests $n tests"
echo "soak: udp_completed $completed tests"
echo "soak: udp_failed_on_a_fault $faulted tests"
echo "soak: udp_firmware_processes $firmwares processes"
# Growth of each process over its life, from its second sample on.
growth=$(awk '{ if (!($1 in first)) { seen[$1]++; if (seen[$1] == 2) first[$1] = $2 } else last[$1] = $2 }
              END { m = 0; for (p in first) if (p in last && last[p] - first[p] > m) m = last[p] - first[p]; print m }' "$tmp/rss")
peak=$(awk '$2 > m { m = $2 } END { print m + 0 }' "$tmp/rss")
echo "soak: udp_rss_growth_max $growth kB"
echo "soak: udp_rss_peak $peak kB"
[ "$growth" -lt 1024 ] || { echo "soak: FAILED: a process grew by $growth kB"; exit 1; }
exit 0

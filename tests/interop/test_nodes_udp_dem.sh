#!/bin/sh
# test_nodes_udp_dem.sh - hardware-in-the-loop against the DEM: the default
# specimen (the bonded-particle model) with every setting at its default, as
# three processes over UDP (the firmware paced at 1 kHz on the wall clock), in
# a private network namespace, completes the test and gives the lockstep run's
# results within the load cell's noise. The plant reports what its step costs
# before the test (the probe) and how it kept the tick during it (step times,
# overruns, queued SYNCs, how far behind); the firmware its sensor timeout (the
# separate processes' 100 ms) and the plant's backlog as it saw it. A plant
# that cannot keep up refuses before it joins the bus, saying what to change,
# and the console then says it never saw the plant.
# About 17 s (the test runs in real time: ~12 s). Skips (77) without a network namespace.
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_nodes_udp_dem: SKIP under make SAN=1: paced on the wall clock (or in a UML guest), and the sanitizers' slowdown is not the machine's"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
[ -x "$T" ] || { echo "test_nodes_udp_dem: $T not built (make)"; exit 1; }
unshare --net -- true 2>/dev/null || { echo "test_nodes_udp_dem: SKIP: no network namespace (needs root)"; exit 77; }
# On the ordinary scheduler any process may hold the plant's core for a
# scheduler slice, and a DEM step leaves too little of the tick to catch up
# (docs/transports.md): the paced DEM plant is promised the tick only with
# SCHED_FIFO, which the nodes ask for.
chrt -f 1 true 2>/dev/null || { echo "test_nodes_udp_dem: SKIP: SCHED_FIFO not permitted here (root or CAP_SYS_NICE)"; exit 77; }
# The DEM on the AVX2 path where the processor has it (the path of most
# users' machines, slower than AVX-512), unless the caller chose one.
if [ -z "${TENSILE_SIMD:-}" ] && grep -qw avx2 /proc/cpuinfo 2>/dev/null; then
    export TENSILE_SIMD=avx2
fi
echo "test_nodes_udp_dem: DEM path ${TENSILE_SIMD:-auto}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi; }

"$T" run --quiet --no-plot --out "$tmp/lockstep"
check "lockstep reference run (DEM, defaults)" [ -s "$tmp/lockstep/results.csv" ]

tests/interop/netns.sh tests/interop/nodes.sh "$T" udp "$tmp/udp" --
rc=$?
[ $rc -eq 77 ] && exit 77
check "three processes over udp complete the DEM test with the default settings (exit $rc)" [ $rc -eq 0 ]
for n in plant firmware console; do sed 's/^/  /' "$tmp/udp/$n.txt"; done
# Within the load cell's noise. Two results the DEM makes more sensitive than
# the rest, measured on lockstep runs whose start was moved by 1-30 ms (as the
# separate processes move it): force_at_break is the filtered force before the
# largest fall of the raw force in the last 16 samples, and the crack takes the
# force down ~0.15 N/ms over them, so the noise and the moment each read lands
# pick the sample (6.6 % apart in lockstep, 25-43 % in separate processes): it
# is a point on the fall, only required valid in both (tolerance 100 %);
# toe_offset is a line's intercept at the bottom of the 10 kN cell's range
# (3.7 % apart). The modulus spread 0.9 %. The yield (method local_maximum)
# is the first fall of the curve, and a bond that breaks early in one run and
# not in the other puts a kink before the peak: one loaded run of many found
# it at 0.57 MPa, the lockstep run at 0.986, both valid. Its four results get
# force_at_break's 100 %: printed side by side, not failed. Everything else
# moved under 0.3 %.
yield_any="yield_stress=1 strain_at_yield=1 elongation_at_yield=1 force_at_yield=1"
check "results match the lockstep run" tests/interop/compare_results.sh \
    "$tmp/lockstep/results.csv" "$tmp/udp/results.csv" 0.01 $yield_any \
    force_at_break=1 toe_offset=0.10 modulus=0.02 modulus_chord=0.02 modulus_regression=0.02
p="$tmp/udp/plant.txt" f="$tmp/udp/firmware.txt"
check "the plant timed its step before the test, against the tick" \
    sh -c "grep -q '^plant: probe_step_p50 [0-9]* us' '$p' && grep -q '^plant: tick_budget 1000 us' '$p'"
check "and found that it can keep up" sh -c "grep -q '^plant: probe_verdict \(fits\|tight\)' '$p'"
check "the plant reports its step times, overruns and lag against the tick" sh -c "
    grep -q '^plant: step_time_p99 [0-9]* us' '$p' && grep -q '^plant: step_time_max [0-9]* us' '$p' &&
    grep -q '^plant: step_overruns [0-9]* (steps over the 1000 us tick)' '$p' &&
    grep -q '^plant: answers_late [0-9]' '$p' && grep -q '^plant: syncs_queued [0-9]' '$p' &&
    grep -q '^plant: behind_max [0-9.]* ticks' '$p'"
check "it stepped every SYNC, answered every one" sh -c "
    s=\$(sed -n 's/^plant: syncs //p' '$p'); t=\$(sed -n 's/^plant: sensor_tx //p' '$p'); [ \"\$s\" -gt 9000 ] && [ \"\$s\" = \"\$t\" ]"
check "the firmware ran with the separate processes' sensor timeout" grep -q "^firmware: sensor_timeout 100 ms" "$f"
check "and reports the plant's backlog as it saw it" grep -q "^firmware: sensor_behind_max [0-9]* ticks" "$f"
# The plant's and the firmware's view of the worst lag agree within a tick or two
# (the plant's is a time, rounded down to ticks; the firmware counts SYNCs).
check "the plant never fell as far behind as the sensor timeout" sh -c "
    b=\$(sed -n 's/^plant: behind_max \([0-9]*\).*/\1/p' '$p'); [ \"\$b\" -lt 100 ]"

# A plant that cannot keep up: 40 times the DEM steps per tick. It refuses before
# joining the bus, with its figures and what to change, and the console (with a
# firmware and no plant) gives up saying it never saw one.
slow="--set dem_steps_per_ms=200"
tests/interop/netns.sh sh -c "
    '$T' plant --bus udp $slow > '$tmp/slow_plant.txt' 2>&1; echo \$? > '$tmp/slow_rc'
    '$T' firmware --bus udp --duration 3 > '$tmp/slow_fw.txt' 2>&1 &
    fw=\$!
    '$T' console --bus udp --out '$tmp/slow' --wait 1 --quiet $slow > '$tmp/slow_console.txt' 2>&1
    echo \$? > '$tmp/slow_console_rc'
    kill -TERM \$fw 2>/dev/null; wait"
sed 's/^/  /' "$tmp/slow_plant.txt"
check "a plant too slow for the tick refuses to start (exit 1)" [ "$(cat "$tmp/slow_rc")" = 1 ]
check "saying its step cost against the tick" \
    grep -q "^tensile plant: a step of this specimen takes [0-9]* us (p99 [0-9]* us) of the 1000 us tick: it cannot keep up" "$tmp/slow_plant.txt"
check "and what to change" sh -c "grep -q 'dem_steps_per_ms' '$tmp/slow_plant.txt' && grep -q 'tensile run' '$tmp/slow_plant.txt' && grep -q '^tensile plant: not started' '$tmp/slow_plant.txt'"
check "its verdict line" grep -q "^plant: probe_verdict too slow" "$tmp/slow_plant.txt"
sed 's/^/  /' "$tmp/slow_console.txt" | grep "tensile console"
check "the console without a plant says so and fails" sh -c "[ \"\$(cat '$tmp/slow_console_rc')\" = 1 ] &&
    grep -q 'does not see its plant' '$tmp/slow_console.txt'"
exit $fail

#!/bin/sh
# soak.sh - make soak: back-to-back tests with random fault plans, for
# SOAK_SECONDS in all (default 600: ten minutes), half in lockstep on the
# in-process bus (tests/soak/soak_run.c: frames accounted exactly, memory of
# one long process), half as processes over UDP in a private network
# namespace (tests/soak/soak_udp.sh: random loss by netem, memory of every
# process). SOAK_SEED (default 1) picks the plans. Not in make test (it takes
# minutes by design); docs/firmware.md, "Soak", has the figures.
set -u
cd "$(dirname "$0")/.." || exit 1
total=${SOAK_SECONDS:-600}
seed=${SOAK_SEED:-1}
half=$((total / 2))
echo "soak: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores; ${half} s in lockstep, ${half} s over UDP, seed $seed"
rc=0
build/tests/soak/soak_run "$half" "$seed" | grep -v '^soak: test ' || rc=1
# the per-test lines are long: keep them in build/soak-lockstep.log
if [ $rc -eq 0 ]; then
    sh tests/soak/soak_udp.sh build/tensile "$half" "$seed" > build/soak-udp.log 2>&1
    urc=$?
    grep -v '^soak: udp test ' build/soak-udp.log
    [ $urc -eq 0 ] || { [ $urc -eq 77 ] && echo "soak: udp part skipped (no network namespace)" || rc=1; }
fi
[ $rc -eq 0 ] && echo "soak: passed" || echo "soak: FAILED"
exit $rc

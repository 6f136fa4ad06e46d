#!/bin/sh
# test_valgrind.sh - valgrind's memcheck on whole runs of `tensile run`, one for
# each specimen kind (elastic, a replayed CSV curve, the DEM: its first half
# second of machine time, a few hundred thousand steps): no invalid read or
# write, no use of an uninitialised value, no leak (definite), or it fails.
# Skips (77) without valgrind, and on a sanitizer build (make SAN=1), which
# checks the same with ASan instead.
set -u
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
command -v valgrind >/dev/null 2>&1 || { echo "test_valgrind: SKIP: valgrind not installed (apt-get install valgrind)"; exit 77; }
if nm "$T" 2>/dev/null | grep -q '__asan_init'; then
    echo "test_valgrind: SKIP: $T is a sanitizer build (make SAN=1 checks memory with ASan)"; exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
# memcheck NAME EXPECTED-EXIT ARGS...: one run under memcheck
memcheck() {
    name=$1; want=$2; shift 2
    valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
        --show-leak-kinds=definite \
        --log-file="$tmp/$name.vg" "$T" run --quiet --no-plot --out "$tmp/$name" "$@" >/dev/null 2>"$tmp/$name.err"
    rc=$?
    if [ "$rc" -eq "$want" ] && [ ! -s "$tmp/$name.vg" ]; then
        echo "ok: $name under memcheck: exit $rc, no finding"
    else
        echo "FAIL: $name under memcheck: exit $rc (want $want)"; head -40 "$tmp/$name.vg"; cat "$tmp/$name.err"
        fails=$((fails + 1))
    fi
}
memcheck elastic 0 --specimen elastic
memcheck csv 0 --specimen csv:tests/golden/curve_in.csv
memcheck fault 1 --specimen elastic --set fault_estop_at_s=2
# The DEM on one thread and on two (OpenMP), half a second each: not broken
# yet, so exit 1 (machine time ran out), with whole files.
memcheck dem_1 1 --max-time 0.5 --set dem_threads=1
memcheck dem_2 1 --max-time 0.5 --set dem_threads=2
[ $fails -eq 0 ]

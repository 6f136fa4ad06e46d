#!/bin/sh
# test_golden.sh - the same seed gives the same files as the code that wrote
# tests/golden/: a default DEM run, an elastic run, a replayed CSV curve and a
# run that faults (E-stop). It guards changes meant to leave behaviour alone
# (a move, a split, a faster kernel): every output file of each run is compared
# byte for byte with its recorded SHA-256, and where one differs the recorded
# results.csv and report.txt are diffed against the new ones to show how.
#
# A change that is meant to change results (a new analysis, a new default)
# rewrites the record: TENSILE_GOLDEN_UPDATE=1 sh tests/integration/test_golden.sh,
# and its commit says why the numbers moved. The DEM's files are the same on
# every SIMD path and thread count (docs/dem.md), so one record serves every
# machine.
set -u
T=build/tensile
G=tests/golden
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0

# case NAME ARGS...: one run into $tmp/NAME (exit status 0 or 1, a fault or
# no break being an outcome the record holds too).
run_case() {
    name=$1; shift
    $T run --quiet --no-plot --seed 1 --out "$tmp/$name" "$@" >"$tmp/$name.stdout" 2>"$tmp/$name.stderr"
    rc=$?
    echo "$rc" >"$tmp/$name/exit_status"
    if [ "$rc" -gt 1 ]; then
        echo "FAIL: $name: tensile run $* exited $rc"; cat "$tmp/$name.stderr"; fails=$((fails + 1))
    fi
}
run_case dem
run_case elastic --specimen elastic
run_case csv --specimen "csv:$G/curve_in.csv"
run_case fault --specimen elastic --set fault_estop_at_s=2

# The record: SHA256SUMS over every file, and the two small files kept whole.
(cd "$tmp" && sha256sum dem/* elastic/* csv/* fault/* | sort -k 2) >"$tmp/SHA256SUMS"
if [ "${TENSILE_GOLDEN_UPDATE:-0}" = 1 ]; then
    cp "$tmp/SHA256SUMS" "$G/SHA256SUMS"
    for c in dem elastic csv fault; do
        mkdir -p "$G/$c"
        cp "$tmp/$c/results.csv" "$tmp/$c/report.txt" "$G/$c/"
    done
    echo "golden: record rewritten in $G"
    exit 0
fi

if cmp -s "$G/SHA256SUMS" "$tmp/SHA256SUMS"; then
    echo "ok: $(wc -l <"$G/SHA256SUMS") files byte-identical to the record in $G"
else
    echo "FAIL: outputs differ from the record in $G:"
    diff "$G/SHA256SUMS" "$tmp/SHA256SUMS"
    for c in dem elastic csv fault; do
        for f in results.csv report.txt; do
            diff -u "$G/$c/$f" "$tmp/$c/$f" | head -40
        done
    done
    fails=$((fails + 1))
fi
[ $fails -eq 0 ]

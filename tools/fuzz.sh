#!/bin/sh
# fuzz.sh - run each fuzz target (make fuzz) from its committed corpus
# (fuzz/corpus/NAME; new inputs go to build/fuzz/corpus-NAME) for FUZZ_SECONDS,
# or for FUZZ_RUNS inputs when that is set, with fuzz/NAME.dict as libFuzzer's
# dictionary where there is one, and print per target one line
#   fuzz: NAME runs N coverage C features F time S s
# A crash, a leak, a sanitizer report or an invariant broken (abort) fails it:
# its input is left in build/fuzz/ (crash-*), to become a regression test.
set -u
[ $# -gt 0 ] || { echo "fuzz: no targets given"; exit 1; }
fails=0
for bin in "$@"; do
    name=$(basename "$bin")
    corpus="fuzz/corpus/$name"
    work="build/fuzz/corpus-$name"
    mkdir -p "$work" "$corpus"
    if [ -n "${FUZZ_RUNS:-}" ]; then limit="-runs=$FUZZ_RUNS"; else limit="-max_total_time=${FUZZ_SECONDS:-60}"; fi
    log="build/fuzz/$name.log"
    dict=""  # fuzz/NAME.dict: words that the target's input is made of
    [ -f "fuzz/$name.dict" ] && dict="-dict=../../fuzz/$name.dict"
    (cd build/fuzz && "../../$bin" $limit $dict -print_final_stats=1 -artifact_prefix="$name-" \
        "../../$work" "../../$corpus") >"$log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
    ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
    if [ $rc -eq 0 ]; then
        echo "fuzz: $name runs ${runs:-?} coverage ${cov:-?} features ${ft:-?}"
    else
        echo "fuzz: $name FAILED (exit $rc), see $log:"; grep -m3 -E 'ERROR|SUMMARY|deadly|abort' "$log"
        fails=$((fails + 1))
    fi
done
[ $fails -eq 0 ]

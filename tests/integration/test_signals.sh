#!/bin/sh
# test_signals.sh - a test stopped by the operator (Ctrl-C, kill, a closed
# terminal) keeps its data: `tensile run` stopped by SIGINT, SIGTERM or SIGHUP at
# a random moment stops the crosshead, records the stop, writes curve.csv,
# can.log, results.csv and report.txt whole, says "interrupted" and exits
# 128 + the signal.
set -u
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi; }

# A random moment within the DEM run's first second of wall time (it takes
# two to three): 100 to 999 ms after the test began, from this shell's pid.
n=0
for pair in INT:2 TERM:15 HUP:1; do
    sig=${pair%:*} num=${pair#*:}
    n=$((n + 1))
    ms=$(( ($$ * 7919 + n * 104729) % 900 + 100 ))
    out="$tmp/$sig"
    $T run --quiet --no-plot --out "$out" 2>"$tmp/$sig.err" &
    pid=$!
    # The test has begun once its part files exist (the packing before it
    # may take a while, longer under a sanitizer): then the random moment.
    i=0
    while [ ! -e "$out/.curve.csv.part" ] && [ $i -lt 300 ]; do sleep 0.05; i=$((i + 1)); done
    sleep "$(awk -v m="$ms" 'BEGIN { printf "%.3f", m / 1000 }')"
    kill -"$sig" "$pid"
    wait "$pid"
    rc=$?
    want=$((128 + num))
    check "SIG$sig after $ms ms: exit $rc (128 + the signal, $want)" [ "$rc" -eq "$want" ]
    check "  every file written whole, no part file left" \
        sh -c "[ -s '$out/curve.csv' ] && [ -s '$out/can.log' ] && [ -s '$out/results.csv' ] && [ -s '$out/report.txt' ] && ! ls -a '$out' | grep -q part"
    check "  curve.csv: its header, then rows of 7 fields, the last one whole" \
        awk -F, 'NR == 1 { ok = ($1 == "time_s") } NR > 1 && NF != 7 { ok = 0 } END { exit !(ok && NR > 1) }' "$out/curve.csv"
    check "  and its file ends with a line end" sh -c "[ \"\$(tail -c 1 '$out/curve.csv' | od -An -c | tr -d ' ')\" = '\\n' ]"
    check "  the stop is on record: the last rows are 'hold', the crosshead at rest" \
        sh -c "tail -n 20 '$out/curve.csv' | awk -F, '\$7 != \"hold\" { bad = 1 } NR == 1 { p = \$2 } \$2 != p { bad = 1 } END { exit bad }'"
    check "  can.log: every line a candump -l frame" \
        sh -c "! grep -Evq '^\\([0-9]+\\.[0-9]{6}\\) [a-z0-9]+ [0-9A-F]{3}#([0-9A-F]{2})*\$' '$out/can.log'"
    check "  results.csv: its header and whole rows" \
        awk -F, 'NR == 1 { ok = ($0 == "name,value,unit,method,valid,note") } NR > 1 && NF < 6 { ok = 0 } END { exit !ok }' "$out/results.csv"
    check "  the report and the message say interrupted by SIG$sig" \
        sh -c "grep -q 'outcome  *interrupted by SIG$sig' '$out/report.txt' && grep -q 'interrupted by SIG$sig' '$tmp/$sig.err'"
done

# Stopped before the test began (while the DEM specimen is packed): no test,
# so no files, and still 128 + the signal.
$T run --quiet --no-plot --out "$tmp/early" 2>"$tmp/early.err" &
pid=$!
sleep 0.02
kill -TERM "$pid"
wait "$pid"
rc=$?
check "SIGTERM before the test began: exit $rc (143), nothing written" sh -c "[ $rc -eq 143 ] && [ ! -e '$tmp/early' ]"
[ $fails -eq 0 ]

#!/bin/sh
# test_calibrate.sh - `tensile calibrate` from the outside, fast: one packing
# seed instead of eight, the fresh pith's 60 MPa and 1.09 MPa through the
# whole machine within 2 %, in at most 3 iterations (3 DEM runs). The
# material file it writes gives, through `--specimen dem:FILE`, the run the
# calibration measured, result for result; a second calibrate finds every
# run done and reruns none; bad usage is refused. The 8-seed calibration of
# the presets is in docs/series.md, with its command.
set -u
T=$(pwd)/build/tensile
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() { desc=$1; shift; if "$@"; then echo "ok: $desc"; else echo "FAIL: $desc"; fails=$((fails + 1)); fi; }

$T calibrate --modulus 60 --strength 1.09 --start fresh --seeds 1 --first-seed 3 --iterations 3 --tol 2 -j 1 \
    --work "$tmp/work" --out "$tmp/fresh.material.csv" >"$tmp/out" 2>"$tmp/err"
rc=$?
check "calibrate exits 0 (converged)" [ $rc -eq 0 ]
check "it says so, with the figures" grep -q "^converged: modulus" "$tmp/out"
check "progress on stderr: each run and each iteration" sh -c "grep -q 'iteration 1: 1 of 1 runs' '$tmp/err' && grep -q 'iteration 1: kn' '$tmp/err'"
rows=$(($(wc -l <"$tmp/work/calibration.csv") - 1))
check "at most 3 iterations ($rows)" [ "$rows" -ge 1 -a "$rows" -le 3 ]
last=$(tail -1 "$tmp/work/calibration.csv")
check "the last step within 2 % of 60 MPa and 1.09 MPa ($last)" \
    awk -F, -v l="$last" 'BEGIN { split(l, f, ","); exit !(f[11] < 2 && f[11] > -2 && f[12] < 2 && f[12] > -2) }'
check "the material file has every DEM key" [ "$(grep -c '^dem_' "$tmp/fresh.material.csv")" -ge 20 ]
# the file through the factory: the same run as the calibration's last
$T run --specimen "dem:$tmp/fresh.material.csv" --seed 3 --set dem_threads=1 --out "$tmp/check" --quiet --no-plot
check "run --specimen dem:FILE exits 0" [ $? -eq 0 ]
it=$(printf '%02d' "$rows")
check "its results.csv is the calibration's, byte for byte" cmp "$tmp/check/results.csv" "$tmp/work/i$it/s3/results.csv"
# again: every run is found done, nothing is rerun, the same file comes out
cp "$tmp/fresh.material.csv" "$tmp/first.csv"
start=$(date +%s)
$T calibrate --modulus 60 --strength 1.09 --seeds 1 --first-seed 3 --iterations 3 --tol 2 -j 1 \
    --work "$tmp/work" --out "$tmp/fresh.material.csv" >/dev/null 2>&1
check "a second calibrate resumes: done within 2 s, the same material" sh -c "[ \$((\$(date +%s) - $start)) -le 2 ] && cmp -s '$tmp/first.csv' '$tmp/fresh.material.csv'"
# bad usage
$T calibrate >/dev/null 2>"$tmp/e1"
check "no targets: exit 2" sh -c "[ $? -eq 2 ] && grep -q 'give --material' '$tmp/e1'"
$T calibrate --material wet >/dev/null 2>"$tmp/e2"
check "--material wet: exit 2" sh -c "[ $? -eq 2 ] && grep -q 'fresh or dry' '$tmp/e2'"
$T calibrate --modulus 60 --strength 1 --start nosuch --work "$tmp/w2" --out "$tmp/never.csv" >/dev/null 2>"$tmp/e3"
check "an unknown start material: exit 2, no file" sh -c "[ $? -eq 2 ] && grep -q 'nosuch' '$tmp/e3' && [ ! -e '$tmp/never.csv' ]"

[ $fails -eq 0 ] && echo "test_calibrate: all passed" || echo "test_calibrate: $fails failed"
[ $fails -eq 0 ]

#!/bin/sh
# bench_series.sh - `tensile series` on the cores: the same series of DEM
# specimens (default preset, 2 x 2 groups, SERIES_BENCH_REPLICATES each,
# default 2: 8 specimens) with -j 1 and -j 2 in fresh directories, and
#   bench: series_speedup_j2 T1/T2 x
#   bench: series_seconds_per_specimen_j1 / _j2 S s   (wall time / specimens)
# A specimen is one whole `tensile run` (a few seconds); -j 2 should take
# about half as long on two free cores (docs/series.md).
set -u
T=${TENSILE:-build/tensile}
reps=${SERIES_BENCH_REPLICATES:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/bench.plan" <<PLAN
specimen = dem
replicates = $reps
variability = 0.05
factor moisture = fresh dry
level moisture fresh = specimen=dem:fresh
level moisture dry = specimen=dem:dry
factor variety = A B
PLAN
n=$((4 * reps))
now() { date +%s.%N; }
t0=$(now); "$T" series "$tmp/bench.plan" --out "$tmp/j1" -j 1 --quiet --no-plot || { echo "bench: FAILED series -j 1"; exit 0; }
t1=$(now); "$T" series "$tmp/bench.plan" --out "$tmp/j2" -j 2 --quiet --no-plot || { echo "bench: FAILED series -j 2"; exit 0; }
t2=$(now)
cmp -s "$tmp/j1/summary.csv" "$tmp/j2/summary.csv" || echo "bench: FAILED series -j 1 and -j 2 summaries differ"
awk -v a="$t0" -v b="$t1" -v c="$t2" -v n="$n" 'BEGIN {
    printf "bench: series_speedup_j2 %.2f x\n", (b - a) / (c - b)
    printf "bench: series_seconds_per_specimen_j1 %.2f s\n", (b - a) / n
    printf "bench: series_seconds_per_specimen_j2 %.2f s\n", (c - b) / n
}'

#!/bin/sh
# bench_lammps.sh - the reference code beside ours: LAMMPS runs bench/lammps_bar.in
# (a bonded bar of about 5 000 spheres, see there) on one core, three times per
# case, and the median bond-steps per second is printed as `bench: NAME VALUE UNIT`.
#
# Usage: tools/bench_lammps.sh [OURS]
#   OURS: our dem_5k_bonds_per_s, as a number or as a file of `make bench` output
#   holding its line; given, the ratios ours / LAMMPS's are printed too.
# Environment: LMP (default lmp), the LAMMPS binary; LAMMPS_STEPS, the timed
# steps of every run (default 5 000 and 3 000, about a second each) and
# LAMMPS_RUNS, the runs per case (default 3): the test's few.
# Where LAMMPS is missing this prints a SKIP line and exits 0.
set -u
LMP=${LMP:-lmp}
root=$(cd "$(dirname "$0")/.." && pwd)
input="$root/bench/lammps_bar.in"
if ! command -v "$LMP" >/dev/null 2>&1; then
    echo "bench: SKIP lammps: not installed (apt-get install lammps)"
    exit 0
fi
ours=""
if [ $# -gt 0 ]; then
    case $1 in
    *[!0-9.eE+-]* | "") [ -r "$1" ] && ours=$(awk '$1 == "bench:" && $2 == "dem_5k_bonds_per_s" { v = $3 } END { print v }' "$1") ;;
    *) ours=$1 ;;
    esac
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
runs=${LAMMPS_RUNS:-3}

# lammps_case MODEL STEPS PREFIX: LAMMPS_RUNS runs; prints the bar's size (first
# case only), the median run's bond-steps per second and microseconds per step,
# and the ratio where ours is known.
lammps_case() {
    model=$1; steps=$2; prefix=$3
    : >"$tmp/rates"
    r=0
    while [ $r -lt "$runs" ]; do
        r=$((r + 1))
        out="$tmp/$model.$r"
        # One core: no mpirun (one MPI rank), one OpenMP thread. Run in $tmp so
        # that nothing (log.lammps, log.cite) lands in the tree.
        (cd "$tmp" && OMP_NUM_THREADS=1 "$LMP" -nocite -log none -screen "$out" \
            -in "$input" -var model "$model" -var steps "$steps" </dev/null >/dev/null 2>&1)
        rc=$?
        # "Loop time of T on 1 procs for N steps with M atoms" (the timed run is
        # the last one; `run 0` before it reports 0 steps) and our own line
        # "lammps_bar: model M atoms N bonds N free N".
        line=$(awk '/^Loop time of/ && $9 > 0 { t = $4; p = $6; n = $9 }
                    /^lammps_bar: model/ { a = $5; b = $7 }
                    END { if (t > 0 && b > 0) print t, p, n, a, b }' "$out" 2>/dev/null)
        if [ $rc -ne 0 ] || [ -z "$line" ]; then
            why=$(grep -m1 -E '^ERROR' "$out" 2>/dev/null)
            echo "bench: FAILED lammps $model (exit $rc${why:+: $why})"
            fails=$((fails + 1))
            return
        fi
        # shellcheck disable=SC2086
        set -- $line
        if [ "$2" != 1 ]; then
            echo "bench: FAILED lammps $model ran on $2 procs, not 1"
            fails=$((fails + 1))
            return
        fi
        atoms=$4; bonds=$5
        awk -v t="$1" -v n="$3" -v b="$5" 'BEGIN { printf "%.6e %.6e\n", b * n / t, t / n * 1e6 }' >>"$tmp/rates"
    done
    if [ "$prefix" = lammps ]; then
        echo "bench: lammps_bar_spheres $atoms spheres"
        echo "bench: lammps_bar_bonds $bonds bonds"
    fi
    med=$(sort -g "$tmp/rates" | sed -n "$(((runs + 1) / 2))p")
    # shellcheck disable=SC2086
    set -- $med
    awk -v p="$prefix" -v r="$1" -v u="$2" 'BEGIN {
        printf "bench: %s_bond_steps_per_s %.3g bond_steps/s\n", p, r
        printf "bench: %s_us_per_step %.1f us\n", p, u }'
    if [ -n "$ours" ]; then
        name=dem_vs_lammps_bond_steps_ratio
        [ "$prefix" = lammps ] || name=dem_vs_${prefix}_bond_steps_ratio
        awk -v n="$name" -v o="$ours" -v r="$1" 'BEGIN { printf "bench: %s %.2f ratio\n", n, o / r }'
    fi
}

# The harmonic bar is the one the issue's ratio is against; the sphere case
# (spins, contacts with history) is the closest to a DEM this build has.
lammps_case bond "${LAMMPS_STEPS:-5000}" lammps
lammps_case sphere "${LAMMPS_STEPS:-3000}" lammps_sphere
[ $fails -eq 0 ]

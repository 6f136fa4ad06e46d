#!/bin/sh
# test_lammps_bench.sh - bench/lammps_bar.in is a valid LAMMPS input for both
# cases and tools/bench_lammps.sh reads its runs: one run of a few steps per case,
# a bar of about 5 000 spheres with more than 4 000 bonds, and the ratio against
# our figure read from bench output. Skipped (77) where LAMMPS is missing.
set -u
LMP=${LMP:-lmp}
if ! command -v "$LMP" >/dev/null 2>&1; then
    echo "lmp not installed (apt-get install lammps): skipped"
    exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# The parser, with our figure read from captured bench output (2e8).
printf 'bench: dem_5k_bonds_per_s 2e+08 bond_steps/s\n' >"$tmp/bench.out"
LAMMPS_STEPS=20 LAMMPS_RUNS=1 tools/bench_lammps.sh "$tmp/bench.out" >"$tmp/out"
rc=$?
cat "$tmp/out"
[ $rc -eq 0 ] || fail "bench_lammps.sh exited $rc"
get() { awk -v n="$1" '$1 == "bench:" && $2 == n { print $3 }' "$tmp/out"; }
spheres=$(get lammps_bar_spheres)
bonds=$(get lammps_bar_bonds)
rate=$(get lammps_bond_steps_per_s)
srate=$(get lammps_sphere_bond_steps_per_s)
ratio=$(get dem_vs_lammps_bond_steps_ratio)
if ! { [ -n "$spheres" ] && [ "$spheres" -ge 4500 ] && [ "$spheres" -le 5500 ]; }; then
    fail "spheres '$spheres', not about 5 000"
fi
if ! { [ -n "$bonds" ] && [ "$bonds" -gt 4000 ]; }; then fail "bonds '$bonds', not > 4000"; fi
awk -v r="${rate:-0}" -v s="${srate:-0}" 'BEGIN { exit !(r > 0 && s > 0) }' || fail "rates '$rate' '$srate'"
awk -v q="${ratio:-0}" -v r="${rate:-0}" 'BEGIN { exit !(r > 0 && (q - 2e8 / r) ^ 2 < 1e-4 + (1e-2 * q) ^ 2) }' ||
    fail "ratio '$ratio' is not 2e8 / $rate"
# Missing LAMMPS: a SKIP line and exit 0.
out=$(LMP=/nonexistent/lmp tools/bench_lammps.sh 1e8)
rc=$?
if ! { [ $rc -eq 0 ] && [ "$out" = "bench: SKIP lammps: not installed (apt-get install lammps)" ]; }; then
    fail "without lmp: exit $rc, '$out'"
fi
[ $fails -eq 0 ] && echo "ok: lammps bench input and parser"
[ $fails -eq 0 ]

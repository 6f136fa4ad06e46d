#!/bin/sh
# test_aarch64_qemu.sh - the DEM core and a whole `tensile run` on 64-bit Arm,
# under qemu-aarch64: builds build-aarch64/ (make cross-aarch64, tools/cross.mk),
# runs the DEM unit tests that qemu gets through in seconds (test_dem_kernel's
# NEON path against the scalar reference, to the bit; test_dem_bond;
# test_dem_vtk), then one whole `tensile run` of the default DEM specimen at
# 25 mm/min (the whole sequence, a fifth of the machine time: about 70 s under
# qemu, 5 mm/min takes five minutes), which must exit 0 and give the native
# x86-64 run's results.csv, curve.csv and can.log byte for byte.
# TENSILE_AARCH64_TESTS=all runs every DEM unit test (tests/unit/dem_core/) on
# both paths (scalar and neon; about 30 minutes under qemu), or name them:
# "test_dem_bond ...".
# Skips (77) where the cross compiler, qemu-aarch64 or the arm64 libraries are
# missing (TENSILE_DEPS=all tools/deps.sh installs them, .ci/run does).
set -u
cd "$(dirname "$0")/../.." || exit 1
skip() { echo "SKIP: $*"; exit 77; }
how="TENSILE_DEPS=all tools/deps.sh installs it"
command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 ||
    skip "aarch64-linux-gnu-gcc not installed (gcc-aarch64-linux-gnu; $how)"
[ -e /usr/aarch64-linux-gnu/include/stdio.h ] ||
    skip "the aarch64 C library headers are missing (libc6-dev-arm64-cross; $how)"
command -v qemu-aarch64 >/dev/null 2>&1 || skip "qemu-aarch64 not installed (qemu-user; $how)"
# The arm64 runtime (Debian multiarch): the loader and C library of libc6:arm64
# and the libraries tools/cross.mk links (XSONAMES).
missing=""
for f in /lib/ld-linux-aarch64.so.1 /usr/lib/aarch64-linux-gnu/libcmocka.so.0 \
         /usr/lib/aarch64-linux-gnu/libcsv.so.3 /usr/lib/aarch64-linux-gnu/libmsgpackc.so.2; do
    [ -e "$f" ] || missing="$missing $f"
done
[ -z "$missing" ] || skip "arm64 libraries missing:$missing (libc6:arm64 libcmocka0:arm64 libcsv3:arm64 libmsgpackc2:arm64; $how)"

t0=$(date +%s)
elapsed() { echo "$(($(date +%s) - t0)) s"; }
make -s cross-aarch64 build/tensile || { echo "FAIL: make cross-aarch64"; exit 1; }
echo "built build-aarch64/ ($(elapsed))"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
qemu_test() { # ENV... BINARY: one test binary under qemu-aarch64
    s=$(date +%s)
    if env "$@" >"$tmp/log" 2>&1; then
        echo "ok: $* ($(($(date +%s) - s)) s)"
    else
        echo "FAIL: $* ($(($(date +%s) - s)) s):"
        cat "$tmp/log"
        fails=$((fails + 1))
    fi
}
if [ -z "${TENSILE_AARCH64_TESTS:-}" ]; then
    qemu_test CMOCKA_TEST_FILTER='neon*' qemu-aarch64 build-aarch64/tests/unit/dem_core/test_dem_kernel
    grep -q '^\[       OK \] neon_gives_the_scalar_bits' "$tmp/log" ||
        { echo "FAIL: the NEON path was not compared with the scalar one"; fails=$((fails + 1)); }
    qemu_test qemu-aarch64 build-aarch64/tests/unit/dem_core/test_dem_bond
    qemu_test qemu-aarch64 build-aarch64/tests/unit/dem_core/test_dem_vtk
else
    tests=""
    if [ "$TENSILE_AARCH64_TESTS" = all ]; then
        for c in tests/unit/dem_core/test_*.c; do tests="$tests $(basename "$c" .c)"; done
    else
        tests=$TENSILE_AARCH64_TESTS
    fi
    for simd in scalar neon; do
        for t in $tests; do qemu_test TENSILE_SIMD=$simd qemu-aarch64 "build-aarch64/tests/unit/dem_core/$t"; done
    done
fi

speed="--set speed_mm_per_min=25"
s=$(date +%s)
# shellcheck disable=SC2086
qemu-aarch64 build-aarch64/tensile run --out "$tmp/arm" --no-plot --quiet $speed
rc=$?
echo "qemu-aarch64 build-aarch64/tensile run $speed: exit $rc ($(($(date +%s) - s)) s)"
# shellcheck disable=SC2086
build/tensile run --out "$tmp/x86" --no-plot --quiet $speed || { echo "FAIL: native tensile run"; exit 1; }
row() { awk -F, -v n="$2" '$1 == n { print $2 }' "$1/results.csv"; }
if [ $rc -ne 0 ]; then
    echo "FAIL: tensile run under qemu-aarch64 exited $rc"; fails=$((fails + 1))
elif ! awk -F, '$1 == "peak_force" && $2 + 0 > 0 { ok = 1 } END { exit !ok }' "$tmp/arm/results.csv"; then
    echo "FAIL: no positive peak_force row in its results.csv:"; cat "$tmp/arm/results.csv"; fails=$((fails + 1))
else
    for n in peak_force tensile_strength; do
        a=$(row "$tmp/arm" $n); x=$(row "$tmp/x86" $n)
        if [ "$a" = "$x" ]; then echo "ok: $n aarch64 $a = x86-64 $x"
        else echo "FAIL: $n aarch64 $a, x86-64 $x"; fails=$((fails + 1)); fi
    done
    # The same operations in the same order on every path and processor (no
    # fused multiply-adds, IEEE sqrt and division): the same bits.
    for f in results.csv curve.csv can.log; do
        if cmp -s "$tmp/arm/$f" "$tmp/x86/$f"; then echo "ok: $f the same, byte for byte, on aarch64 (neon) and x86-64"
        else echo "FAIL: $f differs between aarch64 and x86-64"; fails=$((fails + 1)); fi
    done
fi
echo "aarch64 check: $(elapsed)"
[ $fails -eq 0 ]

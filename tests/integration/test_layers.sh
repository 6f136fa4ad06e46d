#!/bin/sh
# test_layers.sh - tools/check_layers.sh, the house's rules that `make` checks:
# the tree as it is passes, and each kind of break fails with its file named:
# an include up a floor, a ../ include, a call into a folder the table does
# not allow, two modules that call each other in a circle.
set -u
cd "$(dirname "$0")/../.." || exit 1
CC=${CC:-cc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi; }
# refused WHAT PATTERN COMMAND...: the check exits 1 and says PATTERN
refused() {
    what=$1; pattern=$2; shift 2
    if "$@" >"$tmp/out" 2>&1; then
        echo "FAIL: $what: passed"; cat "$tmp/out"; fails=$((fails + 1))
    elif grep -q "$pattern" "$tmp/out"; then
        echo "ok: $what: $(grep -m1 "$pattern" "$tmp/out")"
    else
        echo "FAIL: $what: no '$pattern' in:"; cat "$tmp/out"; fails=$((fails + 1))
    fi
}

# The objects of today's sources (a moved file leaves its old object behind).
objs=$(find build/lib build/proto build/firmware build/hal build/dem_core build/host -name '*.o' 2>/dev/null |
       while read -r o; do src=${o#build/}; [ -f "${src%.o}.c" ] && echo "$o"; done)
[ -n "$objs" ] || { echo "test_layers: build the tree first (make)"; exit 1; }
# shellcheck disable=SC2086
check "the tree follows its rules, includes and calls" sh tools/check_layers.sh $objs

# Includes, in a tree of two small folders.
mkdir -p "$tmp/t/firmware" "$tmp/t/hal" "$tmp/t/host/console"
printf '#include "hal/hal.h"\n#include "proto/proto.h"\n' >"$tmp/t/firmware/ok.c"
refused "firmware including the host" 'firmware may not include host/plant/' \
    sh -c "printf '#include \"host/plant/plant.h\"\n' >'$tmp/t/firmware/up.c'; LAYERS_ROOT='$tmp/t' sh tools/check_layers.sh"
rm -f "$tmp/t/firmware/up.c"
refused "firmware including a HAL backend, not hal.h" 'firmware/bad.c:1' \
    sh -c "printf '#include \"hal/can_mem.h\"\n' >'$tmp/t/firmware/bad.c'; LAYERS_ROOT='$tmp/t' sh tools/check_layers.sh"
rm -f "$tmp/t/firmware/bad.c"
refused "the console including the plant (siblings)" 'host/console may not include host/plant/' \
    sh -c "printf '#include \"host/plant/plant.h\"\n' >'$tmp/t/host/console/c.c'; LAYERS_ROOT='$tmp/t' sh tools/check_layers.sh"
rm -f "$tmp/t/host/console/c.c"
refused "an include by ../" 'not with \.\./' \
    sh -c "printf '#include \"../proto/proto.h\"\n' >'$tmp/t/hal/r.c'; LAYERS_ROOT='$tmp/t' sh tools/check_layers.sh"
rm -f "$tmp/t/hal/r.c"
check "the small tree without them passes" env LAYERS_ROOT="$tmp/t" sh tools/check_layers.sh

# Calls, read from objects: a circle in one folder, a call up a floor.
mkdir -p "$tmp/build/dem_core" "$tmp/build/firmware" "$tmp/build/host/plant"
printf 'int b(int); int a(int x) { return x ? b(x - 1) : 0; }\n' >"$tmp/a.c"
printf 'int a(int); int b(int x) { return x ? a(x - 1) : 1; }\n' >"$tmp/b.c"
printf 'int plant_step(void); int ctl(void) { return plant_step(); }\n' >"$tmp/c.c"
printf 'int plant_step(void) { return 1; }\n' >"$tmp/d.c"
$CC -c "$tmp/a.c" -o "$tmp/build/dem_core/a.o" && $CC -c "$tmp/b.c" -o "$tmp/build/dem_core/b.o" &&
    $CC -c "$tmp/c.c" -o "$tmp/build/firmware/c.o" && $CC -c "$tmp/d.c" -o "$tmp/build/host/plant/d.o" ||
    { echo "FAIL: cannot compile the small objects"; exit 1; }
refused "two modules calling each other" 'in a circle' \
    env LAYERS_ROOT="$tmp/t" sh tools/check_layers.sh "$tmp/build/dem_core/a.o" "$tmp/build/dem_core/b.o"
refused "the firmware calling into the plant" 'firmware may not use host/plant/' \
    env LAYERS_ROOT="$tmp/t" sh tools/check_layers.sh "$tmp/build/firmware/c.o" "$tmp/build/host/plant/d.o"
check "a call down a floor passes" env LAYERS_ROOT="$tmp/t" sh tools/check_layers.sh "$tmp/build/host/plant/d.o"
[ $fails -eq 0 ]

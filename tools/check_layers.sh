#!/bin/sh
# check_layers.sh - the house's rules, checked on every build: which folder may
# include which, and no circle of calls between modules (docs/architecture.md).
#
# Usage: tools/check_layers.sh [OBJECT...]   (from the top of the tree)
#  1. Includes: every `#include "DIR/file.h"` in a folder's sources must name
#     a folder (or a file) that the table below gives that folder; an include
#     of a file beside it is written without a folder. The folders not in the
#     table (tests/, bench/) stand on top and may include anything.
#  2. Calls: with objects given, `nm` says which module uses a symbol that
#     which other defines; those arrows must follow the same table, and
#     `tsort` must find no loop among them (a loop is two modules that cannot
#     be understood, or replaced, one without the other).
# Prints what breaks a rule, file and line, and exits 1; quiet on success but
# for one line.
set -u
# host/series (test series, statistics, calibration) runs each test as its own
# `tensile run` process, so it needs the keys and materials (host/common/,
# host/specimen/) but never the machine itself (no plant, console, lockstep).
# FOLDER: what it may include besides itself. A folder ending in / is any
# file in it; anything else is one file. hal/mps2 (the Cortex-M3 board) is a
# board's application: besides its peripherals it wires hal_sim.c to the
# controller, so it alone in hal/ may reach the firmware's entry points
# (controller.h) and the board's parameter defaults (params.h), as
# host/lockstep does on the host.
rules='
lib:
proto:
hal: proto/
hal/mps2: proto/ hal/ firmware/controller.h firmware/params.h
firmware: proto/ hal/hal.h
dem_core: lib/
host/common: lib/ proto/ hal/ firmware/ dem_core/
host/specimen: lib/ proto/ firmware/ dem_core/ host/common/
host/plant: lib/ proto/ hal/ firmware/ dem_core/ host/common/ host/specimen/
host/console: lib/ proto/ hal/ firmware/ host/common/
host/lockstep: lib/ proto/ hal/ firmware/ dem_core/ host/common/ host/specimen/ host/plant/ host/console/
host/series: lib/ proto/ firmware/ dem_core/ host/common/ host/specimen/
host/cli: lib/ proto/ hal/ firmware/ dem_core/ host/common/ host/specimen/ host/plant/ host/console/ host/lockstep/ host/series/
'
ROOT=${LAYERS_ROOT:-.}
tmp_bad=$(mktemp)
trap 'rm -f "$tmp_bad"' EXIT
# allowed FOLDER TARGET [calls]: 0 when FOLDER may include TARGET (a path from
# the top); with "calls", when it may call into TARGET's folder (a file rule
# such as hal/hal.h opens the folder behind that header to calls).
allowed() {
    folder=$1; target=$2; mode=${3:-}
    [ "$(dirname "$target")" = "$folder" ] && return 0
    line=$(printf '%s\n' "$rules" | grep "^$folder:") || return 0 # not ruled: on top
    for a in ${line#*:}; do
        case $mode/$a in calls/*[!/]) a="$(dirname "$a")/" ;; esac
        case $a in
        */) case $target in "$a"*) return 0 ;; esac ;;
        *) [ "$target" = "$a" ] && return 0 ;;
        esac
    done
    return 1
}
folders=$(printf '%s\n' "$rules" | sed -n 's/^\([a-z_/]*\):.*/\1/p')

# 1. includes
for folder in $folders; do
    [ -d "$ROOT/$folder" ] || continue
    for f in "$ROOT/$folder"/*.[ch] "$ROOT/$folder"/*.inc "$ROOT/$folder"/*.def; do
        [ -f "$f" ] || continue
        # "file.h" beside it, or "dir/.../file.h" from the top; never "../".
        out=$(grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" | sed 's/^\([0-9]*\):[^"]*"\([^"]*\)".*/\1 \2/') || true
        printf '%s\n' "$out" | while read -r ln inc; do
            [ -n "$inc" ] || continue
            rel=${f#"$ROOT"/}
            case $inc in
            ../* | */../*)
                echo "$rel:$ln: #include \"$inc\": name the folder from the top, not with ../"
                echo x >>"$tmp_bad" ;;
            */*)
                if ! allowed "$folder" "$inc"; then
                    echo "$rel:$ln: #include \"$inc\": $folder may not include $(dirname "$inc")/ (docs/architecture.md)"
                    echo x >>"$tmp_bad"
                fi ;;
            esac
        done
    done
done 2>/dev/null

# 2. calls between the objects' modules
if [ $# -gt 0 ]; then
    edges=$(for o in "$@"; do nm --defined-only "$o" | awk -v o="$o" '$2 ~ /^[TDRBC]$/ { print "D", $3, o }'; done
            for o in "$@"; do nm -u "$o" | awk -v o="$o" '{ print "U", $2, o }'; done)
    # "USER DEFINER" for every symbol a module takes from another
    pairs=$(printf '%s\n' "$edges" | awk '$1 == "D" { def[$2] = $3; next }
                                           $1 == "U" && ($2 in def) && def[$2] != $3 { print $3, def[$2] }' | sort -u)
    src() { # build/host/plant/plant.o -> host/plant
        d=$(dirname "$1"); d=${d#*build/}; echo "$d"
    }
    printf '%s\n' "$pairs" | while read -r user definer; do
        [ -n "$user" ] || continue
        uf=$(src "$user"); df=$(src "$definer")
        if ! allowed "$uf" "$df/x.h" calls; then
            echo "$user calls into $definer: $uf may not use $df/ (docs/architecture.md)"
            echo x >>"$tmp_bad"
        fi
    done
    loop=$(printf '%s\n' "$pairs" | tsort 2>&1 >/dev/null | sed -n 's/^tsort: //p' | grep -v 'input contains a loop')
    if [ -n "$loop" ]; then
        echo "modules that call each other in a circle:"; printf '  %s\n' $loop
        echo x >>"$tmp_bad"
    fi
fi
if [ -s "$tmp_bad" ]; then
    echo "check-layers: FAILED: $(wc -l <"$tmp_bad" | tr -d ' ') of the house's rules broken (docs/architecture.md)"
    exit 1
fi
echo "check-layers: includes and calls follow docs/architecture.md${1:+, $# objects, no circle}"

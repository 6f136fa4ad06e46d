#!/bin/sh
# test_mcu_lockstep.sh - the firmware built for the Cortex-M3 board, run under
# qemu in lockstep (tensile run --controller qemu), gives the host build's
# files byte for byte: curve.csv, results.csv, report.txt and can.log, for a
# whole elastic test (with corrupted SLCAN lines thrown at the board, which
# it must reject and count, keeping the run the same) and for an E-stop
# during the pull (the same EMCY, the drive stopped within 2 ticks), a bus-off
# and a controller reset. The DEM
# specimen costs the board what the elastic one does, and the host a minute
# more under emulation: TENSILE_MCU_DEM=1 adds it (docs/mcu.md).
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/mcu/mcu_common.sh
T=build/tensile
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# same NAME WANT_RC ARGS...: the host build and the board, same arguments.
same() {
    name=$1; want=$2; shift 2
    $T run --quiet --no-plot --out "$tmp/$name.host" "$@" 2>"$tmp/$name.host.err"
    rc=$?
    [ "$rc" -eq "$want" ] || fail "$name: the host build exited $rc, not $want"
    start=$(date +%s.%N)
    $T run --no-plot --controller qemu --out "$tmp/$name.mcu" "$@" >"$tmp/$name.mcu.out" 2>"$tmp/$name.mcu.err"
    rc=$?
    end=$(date +%s.%N)
    [ "$rc" -eq "$want" ] || { fail "$name: the board exited $rc, not $want"; cat "$tmp/$name.mcu.err"; }
    for f in curve.csv results.csv report.txt can.log; do
        if cmp -s "$tmp/$name.host/$f" "$tmp/$name.mcu/$f"; then
            echo "ok: $name: $f byte for byte the host build's ($(wc -l <"$tmp/$name.mcu/$f") lines)"
        else
            fail "$name: $f differs from the host build's"
            diff "$tmp/$name.host/$f" "$tmp/$name.mcu/$f" | head -5
        fi
    done
    echo "ok: $name: $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s of wall time on the board"
}
fig() { sed -n "s/^mcu: $2 \([0-9]*\).*/\1/p" "$tmp/$1.mcu.out"; }

# 1. A whole test, 6 corrupted lines before every 50th tick.
export TENSILE_QEMU_NOISE=50
same elastic 0 --specimen elastic --seed 7
unset TENSILE_QEMU_NOISE
noise=$(fig elastic host_noise_lines)
rejected=$(fig elastic slcan_rejected)
refused=$(fig elastic board_refusals)
ticks=$(fig elastic ticks | head -n 1)
if [ -n "$noise" ] && [ "$noise" -gt 0 ] && [ "$rejected" = "$noise" ]; then
    echo "ok: the board rejected and counted all $noise corrupted lines ($(fig elastic slcan_bad_hex) bad hex, $(fig elastic slcan_bad_length) bad length, $(fig elastic slcan_bad_dlc) dlc, $(fig elastic slcan_bad_id) id, $(fig elastic slcan_overlong) overlong) and ran all $ticks ticks"
else
    fail "the board rejected ${rejected:-?} lines of the ${noise:-?} corrupted ones"
fi
# every rejected line but the overlong ones (dropped unread) is answered with BELL
[ "$refused" = $((noise * 5 / 6)) ] && echo "ok: the host counted the board's $refused refusals" ||
    fail "the host counted ${refused:-?} refusals, not $((noise * 5 / 6))"
[ "$(fig elastic host_slcan_rejected)" = 0 ] || fail "the host rejected lines from the board"
hw=$(fig elastic stack_high_water_bytes)
size=$(fig elastic stack_bytes)
if [ -n "$hw" ] && [ "$hw" -gt 0 ] && [ "$hw" -lt "$size" ]; then
    echo "ok: stack high-water mark $hw of $size bytes (painted stack)"
else
    fail "stack high-water ${hw:-?} of ${size:-?} bytes"
fi
grep '^mcu: instructions' "$tmp/elastic.mcu.out"

# 2. The E-stop during the pull: the same files, so the same EMCY; and on the
# board's bus log, the drive off within 2 ticks of the first sample that
# shows the E-stop.
same estop 1 --specimen elastic --seed 7 --set fault_estop_at_s=3
log="$tmp/estop.mcu/can.log"
grep -q ' 081#02FF' "$log" && echo "ok: EMCY 0xFF02 (E-stop) from the board" || fail "no EMCY 0xFF02 in the board's log"
# SENSOR 0x182: Inputs in bits 56..59 (HAL_IN_ESTOP 0x04); DRIVE_CMD 0x202: Enable bit 32
stop=$(awk 'function nib(c) { return index("0123456789ABCDEF", toupper(c)) - 1 }
    { t = substr($1, 2, length($1) - 2) + 0; split($3, m, "#") }
    m[1] == "182" && estop == "" && int(nib(substr(m[2], 16, 1)) / 4) % 2 == 1 { estop = t }
    m[1] == "202" && estop != "" && nib(substr(m[2], 10, 1)) % 2 == 0 { print estop, t; exit }' "$log")
set -- $stop
if [ $# -eq 2 ] && awk -v a="$1" -v b="$2" 'BEGIN { exit !(b - a <= 0.0020001) }'; then
    echo "ok: E-stop seen at $1 s, drive disabled at $2 s (within 2 ticks)"
else
    fail "the drive was not disabled within 2 ticks of the E-stop (${stop:-not found})"
fi
# 3. The runner's faults that reach into the controller's board: a bus-off
# (the board's HAL told so, "#o1") and a controller reset (a second power-on,
# "#i"): the same files as the host build's.
same bus_off 1 --specimen elastic --seed 7 --set fault_bus_off_at_s=2
same reset 1 --specimen elastic --seed 7 --set fault_controller_reset_at_s=2
[ "$(grep -c ' 701#00$' "$tmp/reset.mcu/can.log")" -eq 2 ] && echo "ok: the board booted twice" ||
    fail "the reset board's can.log does not hold two boot-ups"

# 4. On request, the default DEM specimen.
if [ "${TENSILE_MCU_DEM:-0}" = 1 ]; then
    same dem 0 --seed 1
fi
[ $fails -eq 0 ] || exit 1
echo "PASS: the board in lockstep gives the host build's files"

#!/bin/sh
# test_faults.sh - every row of the fault table (docs/firmware.md, "Faults"),
# judged on the files a lab keeps: `tensile run` with the row's fault injected
# must exit as the row says, name the fault, and leave curve.csv, can.log,
# results.csv and report.txt whole and well-formed, with the EMCY on the bus
# (can.log), the last drive command off, and the crosshead at rest in the
# curve's last rows. tests/integration/test_run.c checks the same rows against
# the plant's ground truth (what the crosshead really did, tick by tick).
set -u
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
rows=0
bad() { echo "FAIL: $row: $*"; fails=$((fails + 1)); row_failed=1; }

# A CSV reader that knows quoting, where there is one (CI installs python3
# with python3-can); else the curve alone is checked, by awk (it has no quotes).
PY=""
for p in /usr/bin/python3 python3; do
    if command -v "$p" >/dev/null 2>&1 && "$p" -c 'import csv' 2>/dev/null; then PY=$p; break; fi
done
[ -n "$PY" ] || echo "note: no python3: results.csv is checked for its header only"

# The EMCY code as can.log shows it: 081#LLHH... (little-endian).
emcy_hex() { printf '%02X%02X' $(($1 & 0xFF)) $(($1 >> 8)); }

# row NAME EXIT LAST_STATE OUTCOME EMCY... -- SET...
# LAST_STATE: the state of curve.csv's last row, "-" for any; OUTCOME: what
# report.txt's outcome line must name ("-": nothing); EMCY: codes that must be
# on the bus from the controller (node 1), "none" for none (a lost bus may
# lose the EMCY too: STATUS, sent again and again, still carries the code).
row() {
    row=$1 want_rc=$2 last=$3 outcome=$4; shift 4
    row_failed=0
    codes=""
    while [ "$1" != "--" ]; do codes="$codes $1"; shift; done
    shift
    rows=$((rows + 1))
    out="$tmp/$rows"
    sets=""
    for kv in "$@"; do sets="$sets --set $kv"; done
    # shellcheck disable=SC2086
    $T run --quiet --no-plot --specimen elastic $sets --out "$out" >"$out.log" 2>&1
    rc=$?
    [ "$rc" -eq "$want_rc" ] || bad "exit $rc, not $want_rc: $(tail -n 1 "$out.log")"
    for f in curve.csv can.log results.csv report.txt; do
        [ -s "$out/$f" ] || bad "$f missing or empty"
    done
    ls -a "$out" | grep -q '\.part$' && bad "a .part file was left"
    # curve.csv: the header, then rows of six numbers and a known state
    awk -F, -v last="$last" '
        NR == 1 { if ($0 != "time_s,position_mm,extension_mm,force_n,stress_mpa,strain_pct,state") { print "header: " $0; bad = 1 }; next }
        NF != 7 { print "row " NR ": " NF " fields"; bad = 1 }
        { for (i = 1; i <= 6; i++) if ($i !~ /^-?[0-9]+(\.[0-9]+)?$/) { print "row " NR ": field " i " is " $i; bad = 1 } }
        $7 !~ /^(init|idle|tare|preload|pull|broken|return|jog|hold|fault)$/ { print "row " NR ": state " $7; bad = 1 }
        { state = $7 }
        END { if (NR < 2) { print "no rows"; bad = 1 } else if (last != "-" && state != last) { print "last state " state ", not " last; bad = 1 }
              exit bad }' "$out/curve.csv" >"$out.curve" || bad "curve.csv: $(head -n 3 "$out.curve" | tr '\n' ' ')"
    # at rest: the last 20 rows at one position (a fault stops the crosshead)
    if [ "$last" = fault ]; then
        tail -n 20 "$out/curve.csv" | awk -F, 'NR == 1 { p = $2 } $2 != p { bad = 1 } END { exit bad || NR < 20 }' ||
            bad "the crosshead still moves in curve.csv's last 20 rows"
    fi
    # can.log: every line in candump -l form; the EMCYs; the last DRIVE_CMD off
    grep -Ev '^\([0-9]{10}\.[0-9]{6}\) [a-z0-9]+ [0-9A-F]{3}#([0-9A-F]{2}){0,8}$' "$out/can.log" | head -n 1 >"$out.badlog"
    [ -s "$out.badlog" ] && bad "can.log line not in candump -l form: $(cat "$out.badlog")"
    for c in $codes; do
        [ "$c" = none ] && continue
        grep -q " 081#$(emcy_hex "$c")" "$out/can.log" || bad "no EMCY $c from the controller in can.log"
    done
    drive=$(grep ' 202#' "$out/can.log" | tail -n 1 | sed 's/.*#//')
    case "$drive" in
    ????????00??) ;;
    *) [ "$want_rc" -ne 0 ] && bad "the last DRIVE_CMD in can.log is not off: $drive" ;;
    esac
    # results.csv: its header (and, with python, every row of six fields)
    head -n 1 "$out/results.csv" | grep -qx 'name,value,unit,method,valid,note' || bad "results.csv header"
    if [ -n "$PY" ]; then
        "$PY" - "$out/results.csv" <<'EOF' || bad "results.csv is not well-formed"
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
sys.exit(0 if rows and all(len(r) == 6 for r in rows) else 1)
EOF
    fi
    # report.txt and the message name the outcome
    if [ "$outcome" != - ]; then
        grep '^outcome' "$out/report.txt" | grep -q -- "$outcome" || bad "report.txt's outcome does not say $outcome"
    fi
    [ $row_failed -eq 0 ] && echo "ok: $row"
}

# The seven faults of the first table, then the rest (issue 12's list).
row "E-stop"                 1 fault estop 0xFF02 -- fault_estop_at_s=2
row "overload (force spike)" 1 fault overload 0xFF01 -- fault_force_spike_at_s=2
row "soft travel limit"      1 fault travel_limit 0x8612 -- travel_max_mm=0.3 specimen_strength_mpa=100
row "limit switch"           1 fault travel_limit 0x8612 -- limit_upper_mm=0.25 specimen_strength_mpa=100
row "plant heartbeat lost"   1 fault heartbeat_lost 0x8130 -- fault_heartbeat_stop_at_s=2
row "sensor frames lost"     1 fault sensor_lost 0x7300 -- fault_sensor_stop_at_s=2
row "stall (jam)"            1 fault stall 0x8611 -- fault_jam_at_s=2
row "drive fault"            1 fault drive_fault 0x5000 -- fault_drive_at_s=2
row "host lost"              1 fault host_lost 0xFF03 -- fault_host_stop_at_s=2
row "bus-off"                1 fault bus_off 0x8140 0x7300 -- fault_bus_off_at_s=2
row "sensor frames of the wrong length" 1 fault sensor_lost 0x7300 -- fault_sensor_corrupt_at_s=2
row "sensor values out of range"        1 fault sensor_range 0x7310 0x7305 -- fault_sensor_corrupt_at_s=2 fault_sensor_corrupt_mode=2
row "frames lost, 1 %"       0 -     -           none -- fault_bus_drop_pct=1
row "frames lost, 10 %"      1 fault drive_fault 0x5000 -- fault_bus_drop_pct=10
row "frames lost, 50 ms burst" 1 fault sensor_lost none -- fault_bus_drop_at_s=2
row "ADC saturated"          1 fault sensor_range 0x7310 0xFF01 -- fault_adc_saturate_at_s=2
row "ADC open circuit"       1 fault sensor_range 0x7310 0xFF01 -- fault_adc_open_at_s=2
row "encoder stuck"          1 fault stall 0x8611 -- fault_encoder_stuck_at_s=2
# A controller reset: the test is lost; the curve ends where its telemetry
# did (in the pull), can.log shows the second boot-up, and the report says so.
row "controller reset"       1 pull "controller reset" none -- fault_controller_reset_at_s=2
[ "$(grep -c ' 701#00$' "$tmp/$rows/can.log")" -eq 2 ] || bad "can.log does not hold the second boot-up"
# 1 %: the test completed, with its results
grep -q '^peak_force,' "$tmp/13/results.csv" || { row="frames lost, 1 %"; bad "no peak force in results.csv"; }

echo "$rows rows, $fails failure(s)"
[ $fails -eq 0 ]

#!/bin/sh
# test_cli.sh - the `tensile` command as scripts use it: options, exit codes,
# no partial output on bad input, reproducible files, the output formats.
set -u
T=build/tensile
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() { # DESCRIPTION COMMAND...: the command must succeed
    desc=$1; shift
    if "$@"; then echo "ok: $desc"; else echo "FAIL: $desc"; fails=$((fails + 1)); fi
}
# expect_exit CODE PATTERN ARGS...: exit status CODE, stderr matching PATTERN, and no output dir
expect_exit() {
    code=$1; pattern=$2; shift 2
    out="$tmp/never"
    cmd=$1; shift
    $T "$cmd" --out "$out" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    if [ $rc -ne "$code" ]; then
        echo "FAIL: tensile $cmd $* exited $rc, expected $code"; cat "$tmp/stderr"; fails=$((fails + 1)); return
    fi
    if ! grep -qiE "$pattern" "$tmp/stderr"; then
        echo "FAIL: tensile $cmd $*: no message matching '$pattern':"; cat "$tmp/stderr"; fails=$((fails + 1)); return
    fi
    if [ -e "$out" ]; then
        echo "FAIL: tensile $cmd $* left output behind"; fails=$((fails + 1)); rm -rf "$out"; return
    fi
    echo "ok: tensile $cmd $* -> $code ($(head -1 "$tmp/stderr"))"
}

check "--help exits 0" sh -c "$T --help >/dev/null"
check "run --help exits 0" sh -c "$T run --help | grep -q -- '--specimen'"
check "no command exits 2" sh -c "$T >/dev/null 2>&1; [ \$? -eq 2 ]"
check "unknown command exits 2" sh -c "$T frobnicate >/dev/null 2>&1; [ \$? -eq 2 ]"

expect_exit 2 "unknown or incomplete option" run --bogus
expect_exit 2 "unknown or incomplete option" run --seed
expect_exit 2 "unknown key 'no_such_key'" run --set no_such_key=1
expect_exit 2 "speed_mm_per_min: -5 mm/min is outside" run --set speed_mm_per_min=-5
expect_exit 2 "neck_width_mm: 0 mm is outside" run --set neck_width_mm=0
expect_exit 2 "thickness_mm: 0 mm is outside" run --set thickness_mm=0
expect_exit 2 "not a number" run --set speed_mm_per_min=fast
expect_exit 2 "expected KEY=VALUE" run --set speed_mm_per_min
expect_exit 2 "more decimals" run --set speed_mm_per_min=5.0001
expect_exit 2 "seed wants a decimal integer" run --seed -3
expect_exit 2 "neck width .* must be less than the end width" run --set neck_width_mm=20
expect_exit 2 "unknown specimen" run --specimen rubber
expect_exit 2 "preset" run --specimen dem:nosuch
expect_exit 2 "unexpected argument" run extra
expect_exit 2 "max-time" run --max-time 0
expect_exit 2 "out wants a directory name" run --out ""
expect_exit 2 "seed wants a decimal integer" run --seed " -1"
expect_exit 2 "seed wants a decimal integer" run --seed 0x10
expect_exit 2 "seed wants a decimal integer" run --seed "= 5"
expect_exit 2 "seed wants a decimal integer" run --seed 18446744073709551616
expect_exit 2 "is a directory, not a curve" run --specimen csv:/tmp
expect_exit 2 "line 1: a NUL byte" run --specimen csv:/dev/zero

# params lists the keys scripts rely on
$T params >"$tmp/params" 2>&1
for k in speed_mm_per_min specimen_modulus_mpa specimen_strength_mpa neck_width_mm thickness_mm \
         load_cell_capacity_n preload_n break_threshold_pct; do
    check "params lists $k" grep -q "^$k " "$tmp/params"
done
# each controller key with its object index (subindex 0) and the unit it is stored in
check "params shows sensor_timeout_ms at object 0x2070, stored in ms" \
    grep -qE "^sensor_timeout_ms +0x2070 +ms .* ms +missing sensor samples" "$tmp/params"
check "params shows travel_min_mm at object 0x2030, stored in nm" \
    grep -qE "^travel_min_mm +0x2030 +mm +-20 .* nm +soft travel limit" "$tmp/params"
check "params shows every controller key's object index" sh -c "
    [ \$(grep -cE '^[a-z_0-9]+ +0x20[0-9A-F]{2} ' '$tmp/params') -eq \$(grep -c '^PARAM(' firmware/params.def) ]"

# the object dictionary for CANopen tools: docs/tensile.eds is what `tensile eds`
# writes from the table now (tests/unit/host/common/test_eds.c reads it back)
check "eds --help exits 0" sh -c "$T eds --help | grep -q -- '--out'"
check "eds writes the committed docs/tensile.eds (else: build/tensile eds --out docs/tensile.eds)" \
    sh -c "$T eds | cmp -s - docs/tensile.eds"
check "eds --out FILE writes the same" sh -c "$T eds --out '$tmp/t.eds' && cmp -s '$tmp/t.eds' docs/tensile.eds"
check "eds has sensor_timeout_ms at 0x2070" sh -c "$T eds | grep -A1 -x '\[2070\]' | grep -qx 'ParameterName=sensor_timeout_ms'"
check "eds into a missing directory exits 3" sh -c "$T eds --out '$tmp/no/such/dir/t.eds' 2>/dev/null; [ \$? -eq 3 ]"

# two runs with one seed: byte-identical files; another seed: another curve
check "run A completes" $T run --quiet --no-plot --seed 7 --out "$tmp/a"
check "run B completes" $T run --quiet --no-plot --seed 7 --out "$tmp/b"
check "run C completes" $T run --quiet --no-plot --seed 8 --out "$tmp/c"
for f in curve.csv results.csv can.log report.txt; do
    check "same seed, same $f" cmp -s "$tmp/a/$f" "$tmp/b/$f"
done
check "another seed, another curve" sh -c "! cmp -s '$tmp/a/curve.csv' '$tmp/c/curve.csv'"
check "no part files left" sh -c "! ls -a '$tmp/a' | grep -q part"

# formats
check "curve header has units" sh -c \
    "head -1 '$tmp/a/curve.csv' | grep -qx 'time_s,position_mm,extension_mm,force_n,stress_mpa,strain_pct,state'"
check "curve has thousands of rows" sh -c "[ \$(wc -l <'$tmp/a/curve.csv') -gt 4000 ]"
check "results header" sh -c "head -1 '$tmp/a/results.csv' | grep -qx 'name,value,unit,method,valid,note'"
check "peak_force in N, valid" grep -qE '^peak_force,[0-9]+\.[0-9]{3},N,maximum,1,' "$tmp/a/results.csv"
check "tensile_strength in MPa, valid" grep -qE '^tensile_strength,[01]\.[0-9]{6},MPa,peak_over_area,1,' \
    "$tmp/a/results.csv"
# the default grips' toe reaches into the ISO window: compensated by default, and said so
check "report: a toe detected, compensated" grep -q "^toe  *toe compensation where a toe reaches into the modulus window (ASTM D638): a toe detected, compensated (strains from 0\.0[0-9]* mm)$" "$tmp/a/report.txt"
# (the default preset is calibrated through the machine to the fresh pith's 60 MPa, docs/series.md)
check "results: the modulus toe compensated" grep -qE '^modulus,6[0-9]\.[0-9]{3},MPa,chord,1,.*toe compensated: from the corrected zero$' "$tmp/a/results.csv"
check "results: toe_offset is the zero" grep -qE '^toe_offset,0\.0[0-9]{5},mm,toe,1,".*a toe in the modulus window: compensated, the zero of every strain"$' "$tmp/a/results.csv"
check "can.log is candump -l" sh -c \
    "! grep -vE '^\([0-9]{10}\.[0-9]{6}\) vcan0 [0-9A-F]{3}#([0-9A-F]{2}){0,8}$' '$tmp/a/can.log' | grep -q ."
check "can.log starts with the controller's boot-up" sh -c "head -1 '$tmp/a/can.log' | grep -q ' 701#00$'"
if command -v log2asc >/dev/null 2>&1; then
    check "log2asc reads can.log" sh -c "log2asc -I '$tmp/a/can.log' -O '$tmp/a.asc' vcan0 && [ \$(wc -l <'$tmp/a.asc') -gt 1000 ]"
else
    echo "skip: log2asc (can-utils) not installed"
fi

# curve.csv and results.csv: one definition of stress and strain (docs/analysis.md):
# stress = force / neck section, strain = (extension - zero) / gauge length, the
# zero being toe_offset where the strains are toe-compensated (the default
# grips' toe on a 100 N cell: compensated by default)
check "elastic run, 100 N cell" $T run --quiet --no-plot --specimen elastic --set load_cell_capacity_n=100 --out "$tmp/t"
res() { awk -F, -v k="$1" '$1 == k { print $2 }' "$tmp/t/results.csv"; }
zero=$(res toe_offset); sab=$(res strain_at_break); eab=$(res elongation_at_break)
check "the run's strains are toe-compensated" grep -q '^strain_at_break,.*toe compensated' "$tmp/t/results.csv"
check "curve.csv strain_pct = (extension_mm - toe_offset) / 50 mm, every row" awk -F, -v z="$zero" \
    'NR > 1 { d = $6 - 100 * ($3 - z) / 50; if (d > 6e-6 || d < -6e-6) bad++ } END { exit bad > 0 }' "$tmp/t/curve.csv"
check "curve.csv stress_mpa = force_n / 10 mm^2, every row" awk -F, \
    'NR > 1 { d = $5 - $4 / 10; if (d > 6e-7 || d < -6e-7) bad++ } END { exit bad > 0 }' "$tmp/t/curve.csv"
check "curve.csv at the break point: results.csv's strain_at_break" awk -F, -v z="$zero" -v e="$eab" -v s="$sab" \
    'NR > 1 && $7 == "pull" && $3 <= e + z + 1e-9 { last = $6 } END { d = s - last; exit !(d >= -1e-4 && d < 5e-4) }' \
    "$tmp/t/curve.csv"

# a fault: outputs still written, exit 1, the EMCY named
$T run --quiet --no-plot --set fault_estop_at_s=2 --out "$tmp/f" 2>"$tmp/f.err"
rc=$?
check "E-stop run exits 1" [ $rc -eq 1 ]
check "E-stop named" grep -q "estop" "$tmp/f.err"
check "E-stop run still leaves its curve" [ -s "$tmp/f/curve.csv" ]
check "E-stop EMCY in the log" grep -q ' 081#02FF' "$tmp/f/can.log"
# and what came after it is recorded too: the crosshead at rest, the drive off
check "after the E-stop the record goes on: its last 50 rows in fault, at rest" \
    sh -c "tail -n 50 '$tmp/f/curve.csv' | awk -F, '\$7 != \"fault\" { bad = 1 } NR == 1 { p = \$2 } \$2 != p { bad = 1 } END { exit bad || NR < 50 }'"
check "  and the last drive commands disable the drive at zero speed" \
    sh -c "grep ' 202#' '$tmp/f/can.log' | tail -n 20 | grep -vq ' 202#0000000000' && exit 1 || exit 0"

# an output that cannot be written: exit 3
# a replayed curve in a spreadsheet's spelling; the report says what the
# machine added to it (toe, frame, load cell), and the return stays unloaded
printf 'Extension (mm),Force (N)\n0,0\n0.5,12.0\n0.6,14.0\n0.601,0\n' >"$tmp/sheet.csv"
check "a CSV curve with the header 'Extension (mm),Force (N)' runs" \
    $T run --quiet --no-plot --specimen "csv:$tmp/sheet.csv" --set load_cell_capacity_n=100 --out "$tmp/sheet"
check "its report names what the machine adds" grep -q "replayed curve.*machine adds" "$tmp/sheet/report.txt"
check "  the grips' toe among it" grep -q "grip_toe_mm 0.050 mm" "$tmp/sheet/report.txt"
check "and once broken it carries nothing on the way back" \
    awk -F, '$7 == "return" && $4 > 0.5 { bad = 1 } END { exit bad }' "$tmp/sheet/curve.csv"
# no shell ever sees a path the user gave (the plot runs gnuplot without one)
rm -f "$tmp/PWNED"
check "an output path with shell in it is only a path" \
    $T run --quiet --specimen elastic --set load_cell_capacity_n=100 --out "$tmp/x';touch $tmp/PWNED;'"
check "  and runs nothing" [ ! -e "$tmp/PWNED" ]
if command -v gnuplot >/dev/null 2>&1; then
    check "  its plot is made there all the same" [ -s "$tmp/x';touch $tmp/PWNED;'/plot.png" ]
fi
$T run --quiet --no-plot --out /proc/no/such/dir >/dev/null 2>"$tmp/io.err"
check "unwritable output exits 3" [ $? -eq 3 ]

echo "test_cli: $fails failure(s)"
[ $fails -eq 0 ]

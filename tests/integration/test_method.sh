#!/bin/sh
# test_method.sh - test method files (host/common/method.c, docs/methods.md):
# `tensile method save` then `--method` gives back every key, a run with the
# method is the run with the same --sets byte for byte and echoes it in
# report.txt, a --set wins over the file, and every kind of bad line is an
# error naming the file and the line that writes nothing and changes nothing.
set -u
T=build/tensile
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
ok() { echo "ok: $1"; }
fail() { echo "FAIL: $1"; fails=$((fails + 1)); }
check() { # DESCRIPTION COMMAND...: the command must succeed
    desc=$1; shift
    if "$@"; then ok "$desc"; else fail "$desc"; fi
}

# Every method key at a value other than its default, and two keys beyond the
# method's (the elastic specimen's strength, a DEM key): KEY=VALUE pairs.
pairs="speed_mm_per_min=10 return_speed_mm_per_min=60 preload_n=0.2 tare_ms=150 telemetry_period_ms=3
neck_width_mm=4 thickness_mm=2.5 gauge_length_mm=45 specimen_length_mm=85 end_width_mm=14 neck_length_mm=24
fillet_radius_mm=12 load_cell_capacity_n=5000 overload_pct=90 verified_range_min_pct=0.5 modulus_method=2
modulus_strain_lo_pct=0.06 modulus_strain_hi_pct=0.3 modulus_force_lo_n=1.5 modulus_force_hi_n=6
toe_compensation=1 yield_dip_pct=3 yield_offset_pct=0.25 break_threshold_pct=40 break_activation_n=0.8
break_sharp_drop_pct=6 specimen_strength_mpa=0.9 dem_friction=0.55"
sets=""
for p in $pairs; do sets="$sets --set $p"; done

check "help lists the method command" sh -c "$T help | grep -q '^  method '"
check "method --help describes the file" sh -c "$T method --help | grep -q 'KEY = VALUE'"
check "run --help names --method" sh -c "$T run --help | grep -q -- '--method FILE'"

# save: the defaults, each key with its unit, range and meaning as a comment
check "method save of the defaults" $T method save "$tmp/default.method"
check "the default method has the 26 method keys" \
    sh -c "[ \$(grep -c '^[a-z_]* = ' '$tmp/default.method') -eq 26 ]"
check "a key's line carries unit, range, default and meaning" \
    grep -qx 'speed_mm_per_min = 5 *# mm/min, 0.001..1000, default 5: crosshead speed of the pull' "$tmp/default.method"
check "no part file left" sh -c "! ls -a '$tmp' | grep -q part"
check "method save - writes to stdout" sh -c "$T method save - | cmp -s - '$tmp/default.method'"

# round trip: save with every key set, load it, save again: the same file
# shellcheck disable=SC2086
check "method save with every key set" $T method save "$tmp/a.method" $sets
missing=""
for p in $pairs; do
    key=${p%%=*}; value=${p#*=}
    grep -q "^$key = $value " "$tmp/a.method" || missing="$missing $p"
done
check "every key set is in the file with its value (missing:$missing)" [ -z "$missing" ]
check "method save --method gives the same file back (round trip)" \
    sh -c "$T method save '$tmp/b.method' --method '$tmp/a.method' && cmp '$tmp/a.method' '$tmp/b.method'"

# a run with the method is the run with the same --sets
check "run --method completes" $T run --quiet --no-plot --specimen elastic --method "$tmp/a.method" --out "$tmp/m"
# shellcheck disable=SC2086
check "run --set (the same keys) completes" $T run --quiet --no-plot --specimen elastic $sets --out "$tmp/s"
for f in curve.csv results.csv can.log; do
    check "$f of --method equals $f of the --sets" cmp -s "$tmp/m/$f" "$tmp/s/$f"
done
check "report.txt names the method file" grep -q "^test method     $tmp/a.method\$" "$tmp/m/report.txt"
missing=""
for p in $pairs; do grep -q "  $p\\( \\|\$\\)\\|     $p\\( \\|\$\\)" "$tmp/m/report.txt" || missing="$missing $p"; done
check "report.txt echoes every key of the method (missing:$missing)" [ -z "$missing" ]
check "report.txt shows the method's cross-section (4 x 2.5 mm, gauge 45 mm)" \
    grep -q '^cross-section   4.000 mm x 2.500 mm (neck), gauge length 45.000 mm' "$tmp/m/report.txt"
check "the results follow the method: the regression modulus is the modulus" \
    sh -c "grep '^modulus,' '$tmp/m/results.csv' | cut -d, -f4 | grep -qx regression"

# --set wins over the method file, before or after --method
check "--set after --method wins" sh -c \
    "$T method save - --method '$tmp/a.method' --set speed_mm_per_min=11 | grep -q '^speed_mm_per_min = 11 '"
check "--set before --method wins" sh -c \
    "$T method save - --set speed_mm_per_min=11 --method '$tmp/a.method' | grep -q '^speed_mm_per_min = 11 '"
check "the rest comes from the file" sh -c \
    "$T method save - --set speed_mm_per_min=11 --method '$tmp/a.method' | grep -q '^neck_width_mm = 4 '"
check "report.txt marks a --set over the file with *" sh -c \
    "$T run --specimen elastic --method '$tmp/a.method' --set speed_mm_per_min=11 --no-plot --out '$tmp/o' >/dev/null &&
     grep -q '\\*speed_mm_per_min=11' '$tmp/o/report.txt' && grep -q '  return_speed_mm_per_min=60' '$tmp/o/report.txt'"

# Bad files: exit 2, the file and the line named, nothing written, and a
# directory holding a finished test keeps it byte for byte.
check "a finished test to keep" $T run --quiet --no-plot --specimen elastic --out "$tmp/keep"
(cd "$tmp/keep" && sha256sum ./*) >"$tmp/keep.sums"
bad() { # NAME PATTERN [CONTENT]: a method file with CONTENT (none: no file) must be refused with PATTERN
    name=$1; pattern=$2
    [ $# -lt 3 ] || printf '%b' "$3" >"$tmp/$name.method"
    $T run --quiet --no-plot --specimen elastic --method "$tmp/$name.method" --out "$tmp/keep" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -ne 2 ]; then fail "$name: exit $rc, expected 2"; cat "$tmp/err"; return; fi
    if ! grep -q -- "$pattern" "$tmp/err"; then fail "$name: no '$pattern' in: $(cat "$tmp/err")"; return; fi
    if ! (cd "$tmp/keep" && sha256sum -c --quiet "$tmp/keep.sums") || ls -a "$tmp/keep" | grep -q part; then
        fail "$name: the finished test in the output directory changed"; return
    fi
    ok "$name -> 2 ($(cat "$tmp/err"))"
}
bad unknown_key "$tmp/unknown_key.method:4: unknown key 'speed_mm_per_s'" \
    '# a method\nspeed_mm_per_min = 5\n\nspeed_mm_per_s = 5\n'
bad not_a_number "$tmp/not_a_number.method:2: preload_n: 'light' is not a number" \
    'speed_mm_per_min = 5\npreload_n = light # comment\n'
bad with_unit "$tmp/with_unit.method:1: speed_mm_per_min: '5 mm/min' is not a number" 'speed_mm_per_min = 5 mm/min\n'
bad out_of_range "$tmp/out_of_range.method:3: neck_width_mm: 0 mm is outside" '\n\nneck_width_mm = 0\n'
bad decimals "$tmp/decimals.method:1: speed_mm_per_min: 5.0001 has more decimals" 'speed_mm_per_min=5.0001\n'
bad twice "$tmp/twice.method:3: preload_n is set again (first on line 1)" 'preload_n = 1\ntare_ms = 100\npreload_n = 2\n'
bad no_equals "$tmp/no_equals.method:2: expected KEY = VALUE, got 'tare_ms 100'" 'preload_n = 1\ntare_ms 100\n'
bad no_value "$tmp/no_value.method:1: tare_ms: no value after '='" 'tare_ms =\n'
bad no_key "$tmp/no_key.method:1: no key before '='" '= 5\n'
bad empty "$tmp/empty.method: no KEY = VALUE line" '# only a comment\n\n'
bad crlf_then_bad "$tmp/crlf_then_bad.method:2: unknown key 'x'" 'preload_n = 1\r\nx = 1\r\n'
bad missing_file "$tmp/missing_file.method: cannot read the method file: No such file"
bad nul_byte "$tmp/nul_byte.method:2: a NUL byte: not a text file" 'preload_n = 1\npreload_n\0 = 2\n'
bad long_line "$tmp/long_line.method:1: line longer than 4096 bytes" "# $(head -c 5000 /dev/zero | tr '\0' x)\n"
check "a device without line feeds is refused, not read for ever" sh -c \
    "$T run --method /dev/zero --out '$tmp/z' 2>&1 | grep -q '/dev/zero:1: a NUL byte' && [ ! -e '$tmp/z' ]"
check "a directory is refused" sh -c "$T run --method '$tmp' --out '$tmp/z' 2>&1 | grep -q 'Is a directory'"
# a bad line after good ones changes nothing: the good keys are not kept
check "method save with a bad file writes nothing" sh -c \
    "printf 'speed_mm_per_min = 9\nbogus = 1\n' >'$tmp/half.method';
     $T method save '$tmp/half.out' --method '$tmp/half.method' 2>/dev/null; [ \$? -eq 2 ] && [ ! -e '$tmp/half.out' ]"
check "a second --method is refused" sh -c \
    "$T method save - --method '$tmp/a.method' --method '$tmp/a.method' 2>&1 >/dev/null | grep -q 'one method at a time'"
check "method save refuses crossed windows, writes nothing" sh -c \
    "$T method save '$tmp/x.method' --set modulus_strain_lo_pct=0.3 --set modulus_strain_hi_pct=0.2 2>/dev/null;
     [ \$? -eq 2 ] && [ ! -e '$tmp/x.method' ]"
check "method save into a missing directory exits 3" sh -c \
    "$T method save '$tmp/no/such/x.method' 2>/dev/null; [ \$? -eq 3 ]"
check "method without save exits 2" sh -c "$T method load x 2>/dev/null; [ \$? -eq 2 ]"

# console and plant take --method through the same shared option, before any bus is opened
check "console --method names the bad line" sh -c \
    "$T console --bus udp --method '$tmp/twice.method' --out '$tmp/c' 2>&1 | grep -q 'twice.method:3:' && [ ! -e '$tmp/c' ]"
check "plant --method names the bad line" sh -c \
    "$T plant --bus udp --method '$tmp/unknown_key.method' 2>&1 | grep -q 'unknown_key.method:4:'"

echo "test_method: $fails failed"
[ "$fails" -eq 0 ]

#!/bin/sh
# test_console_tmux.sh - the interactive console (docs/console.md) driven by
# keys under tmux, against a plant and a firmware paced at 1 kHz, three
# processes over UDP in a private network namespace. The console attaches
# (no boot-up needed: its state comes from STATUS), and by typed commands
# and keys it: reads a parameter by SDO; jogs up and back down (the live
# position moves); tares; starts a test (the method downloaded, then START);
# shows live values that are curve.csv's row of the time it shows; gets the
# controller's SDO abort for a test key written mid-pull; and stops the test
# mid-pull with Space. The crosshead is then at rest (the plant's truth at
# its exit), and the test's files are whole and say it was stopped. A
# malformed method file is refused by its line; a good one is loaded and
# downloaded at the start.
# Takes about 20 s. Skips (77) without tmux or a network namespace, and under
# make SAN=1 (paced on the wall clock).
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_console_tmux: SKIP under make SAN=1: paced on the wall clock"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
[ -x "$T" ] || { echo "test_console_tmux: $T not built (make)"; exit 1; }
command -v tmux >/dev/null 2>&1 || { echo "test_console_tmux: SKIP: tmux not installed (tools/deps.sh installs it)"; exit 77; }
unshare --net -- true 2>/dev/null || { echo "test_console_tmux: SKIP: no network namespace (needs root)"; exit 77; }

if [ "${1:-}" != "--inside" ]; then
    tmp=$(mktemp -d)
    trap 'tmux -S "$tmp/tmux.sock" kill-server 2>/dev/null; rm -rf "$tmp"' EXIT
    tests/interop/netns.sh "$0" --inside "$tmp"
    exit $?
fi

# ---- inside the namespace -------------------------------------------------------
tmp=$2
T=$(cd "$(dirname "$T")" && pwd)/$(basename "$T")
fail=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi; }
tm() { tmux -S "$tmp/tmux.sock" "$@"; }
screen() { tm capture-pane -p -t console; }
# wait_for SECONDS PATTERN: until the screen shows PATTERN (grep -E), or false.
wait_for() {
    end=$(( $(date +%s) + $1 ))
    while [ "$(date +%s)" -le "$end" ]; do
        screen | grep -Eq "$2" && return 0
        sleep 0.1
    done
    echo "  (waited $1 s for /$2/; the screen:)"; screen | sed 's/^/  | /'
    return 1
}
# field NAME UNIT: the number after NAME on the screen ("position  0.123456 mm").
field() { screen | sed -n "s/.*$1 *\(-*[0-9][0-9.]*\) $2.*/\1/p" | head -1; }

# A 10 kN cell as the firmware boots with: the values read right before the
# first START's downloads too. The elastic specimen breaks after ~11 s.
opts="--specimen elastic"
# shellcheck disable=SC2086
"$T" plant --bus udp --idle-exit 2 $opts > "$tmp/plant.txt" 2>&1 &
plant=$!
sleep 0.3
"$T" firmware --bus udp > "$tmp/firmware.txt" 2>&1 &
firmware=$!
sleep 0.5 # the machine runs before the console joins it
tm new-session -d -s console -x 110 -y 44 \
    "'$T' console --bus udp --out '$tmp/test' --no-plot $opts 2>'$tmp/console.err'; echo \$? > '$tmp/console.rc'; sleep 60"

check "the console attaches: idle from STATUS, the plant seen" wait_for 10 "state idle .*plant-ok"
tm send-keys -t console "get speed_mm_per_min" Enter
check "get by SDO: the controller's speed, 5 mm/min" wait_for 5 "speed_mm_per_min = 5 mm/min \(object 0x2001: 5000\)"
tm send-keys -t console "set speed_mm_per_min fast" Enter
check "a bad value is refused before anything is sent" wait_for 3 "set: .*speed_mm_per_min.*nothing sent"
tm send-keys -t console "warp 9" Enter
check "an unknown command says so" wait_for 3 "unknown command 'warp'"

# Jog: up at 12 mm/min for half a second or more (Up key), stop (Space),
# back down. Slow, so that a loaded machine's delays (a longer jog) stay far
# from the elastic specimen's break (0.9 mm of stretch).
p0=$(field position mm)
tm send-keys -t console "speed 12" Enter
wait_for 3 "speed: jog at 12 mm/min" >/dev/null
tm send-keys -t console Up
check "Up jogs: state jog" wait_for 5 "state jog"
sleep 0.5
tm send-keys -t console Space
check "Space stops the jog: idle" wait_for 5 "state idle "
sleep 0.3
p1=$(field position mm)
echo "  position before the jog $p0 mm, after $p1 mm"
check "the jog moved the crosshead up (0.05 mm or more)" awk -v a="$p0" -v b="$p1" 'BEGIN { exit !(b - a >= 0.05) }'
tm send-keys -t console Down
check "Down jogs back" wait_for 5 "state jog"
sleep 0.5
tm send-keys -t console Space
wait_for 5 "state idle " >/dev/null
p2=$(field position mm)
echo "  after jogging back down: $p2 mm"
check "the jog down moved it down (0.05 mm or more)" awk -v a="$p1" -v b="$p2" 'BEGIN { exit !(a - b >= 0.05) }'

# A method: a malformed file is refused by its line and changes nothing; a
# good one (tensile method save) is the next start's.
printf 'speed_mm_per_min = 6\nsped_mm_per_min = 3\n' > "$tmp/bad.method"
"$T" method save "$tmp/lab.method" --set speed_mm_per_min=6 > /dev/null
tm send-keys -t console "load $tmp/bad.method" Enter
check "load of a malformed method: its line named, the method unchanged" \
    wait_for 3 "load: .*bad.method:2: unknown key 'sped_mm_per_min'"
check "  still the defaults' 5 mm/min" wait_for 3 "^method    \(defaults and --set\)   speed 5 mm/min"
tm send-keys -t console "load $tmp/lab.method" Enter
check "load of a good method: the next start's, 6 mm/min" wait_for 3 "^method    .*lab.method   speed 6 mm/min"

# Tare at rest (ten still samples; a coasting crosshead would be refused).
sleep 0.5
tm send-keys -t console "tare" Enter
check "tare: TARE sent, the controller says tared" wait_for 5 "state idle .*\[tared"

# Start: the downloads, START, the pull.
tm send-keys -t console "start" Enter
check "start: the parameters downloaded, then the pull" wait_for 10 "state pull"
check "2 s into the pull" wait_for 10 "recording into .* t [2-9]\.[0-9]{3} s"
screen > "$tmp/live.txt"
echo "  the screen, live:"; sed -e 's/[[:space:]]*$//' -e '/^$/d' -e 's/^/  | /' "$tmp/live.txt"
t_live=$(sed -n 's/.* t \([0-9.]*\) s.*/\1/p' "$tmp/live.txt" | head -1)
f_live=$(sed -n 's/^force *\([-0-9.]*\) N.*/\1/p' "$tmp/live.txt" | head -1)
x_live=$(sed -n 's/^position *\([-0-9.]*\) mm.*/\1/p' "$tmp/live.txt" | head -1)
e_live=$(sed -n 's/.*extension *\([-0-9.]*\) mm.*/\1/p' "$tmp/live.txt" | head -1)
check "the chart draws the curve" sh -c "grep -c '\*' '$tmp/live.txt' | awk '{ exit !(\$1 >= 5) }'"
tm send-keys -t console "set speed_mm_per_min 6" Enter
check "a test key written mid-pull: the controller's SDO abort, shown" \
    wait_for 5 "set speed_mm_per_min: SDO abort 0x08000022, not now"

# Stop mid-pull with Space: HOLD, the record ends.
tm send-keys -t console Space
check "Space stops the test mid-pull: hold" wait_for 5 "state hold"
check "and the test's record ends" wait_for 5 "test 1 ended: stopped by the operator; files in"
echo "  the screen after the stop:"
screen | sed -e 's/[[:space:]]*$//' -e '/^$/d' -e 's/^/  | /'
tm send-keys -t console "quit" Enter
end=$(( $(date +%s) + 5 ))
while [ ! -s "$tmp/console.rc" ] && [ "$(date +%s)" -le "$end" ]; do sleep 0.1; done
check "quit: the console exits 0" [ "$(cat "$tmp/console.rc" 2>/dev/null)" = 0 ]
screen | grep '^console: ' | sed 's/^/  /' # its summary, left in the pane
kill -TERM "$firmware"
wait "$firmware"
wait "$plant"
grep -E "crosshead_(position|velocity)|drive_enabled" "$tmp/plant.txt" | sed 's/^/  /'
check "the crosshead at rest after the stop, its drive off (the plant's truth)" \
    sh -c "grep -q 'plant: crosshead_velocity 0.000000 mm/s' '$tmp/plant.txt' && grep -q 'plant: drive_enabled 0' '$tmp/plant.txt'"

# The record: the batch console's files, the live values one of its rows.
d=$tmp/test
check "curve.csv, results.csv, report.txt, can.log written" \
    sh -c "[ -s '$d/curve.csv' ] && [ -s '$d/results.csv' ] && [ -s '$d/report.txt' ] && [ -s '$d/can.log' ]"
row=$(grep "^$t_live," "$d/curve.csv")
echo "  live: t $t_live s, force $f_live N, position $x_live mm, extension $e_live mm"
echo "  curve.csv: $row"
same_row() { [ -n "$row" ] && [ "$(echo "$row" | cut -d, -f2,3,4)" = "$x_live,$e_live,$f_live" ]; }
check "the live values are curve.csv's row at t $t_live s" same_row
check "the curve pulls, then holds: stopped before the break" \
    sh -c "grep -q ',pull$' '$d/curve.csv' && tail -1 '$d/curve.csv' | grep -q ',hold$' && ! grep -q ',broken$' '$d/curve.csv'"
check "report.txt says the operator stopped it" grep -q "stopped by the operator" "$d/report.txt"
check "report.txt names the loaded method" grep -q "lab.method" "$d/report.txt"
check "the loaded method's 6 mm/min (6000 um/min) downloaded to object 0x2001" \
    grep -q " 601#2301200070170000$" "$d/can.log"
check "the method was downloaded before START (can.log: SDO downloads, then HOST_CMD START)" \
    sh -c "grep -n ' 601#23' '$d/can.log' | head -1 | cut -d: -f1 > '$tmp/first_sdo'; \
           grep -n ' 201#01' '$d/can.log' | head -1 | cut -d: -f1 > '$tmp/start'; \
           [ -s '$tmp/start' ] && [ \"\$(cat '$tmp/first_sdo')\" -lt \"\$(cat '$tmp/start')\" ]"
exit $fail

#!/bin/sh
# bench.sh - every benchmark, one line per figure: `bench: NAME VALUE UNIT`.
# Wall-clock figures are medians of repeated runs (the machine is shared and
# noisy); instruction counts come from callgrind and repeat exactly. LAMMPS
# runs beside the DEM after the binaries (tools/bench_lammps.sh, docs/dem.md).
set -u
# Every figure depends on the processor: name it (and its vector extensions).
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1)
[ -n "$cpu" ] || cpu=$(uname -m)
flags=$(grep -m 1 -o -w -E 'avx2|avx512f|asimd' /proc/cpuinfo 2>/dev/null | sort -u | tr '\n' ' ')
export TENSILE_BENCH_CPU="$cpu ($(nproc) cores; ${flags% })"
echo "bench: INFO cpu $TENSILE_BENCH_CPU"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Each binary's lines go to the screen as they come (line-buffered where
# stdbuf is there) and into $tmp/bench.out, where the LAMMPS comparison finds
# bench_dem's dem_5k_bonds_per_s.
lb=""
command -v stdbuf >/dev/null 2>&1 && lb="stdbuf -oL"
for b in "$@"; do { $lb "$b" || echo "bench: FAILED $b"; } | tee -a "$tmp/bench.out"; done
# The firmware on the emulated Cortex-M3 board (skipped where the tools are missing).
"$(dirname "$0")/bench_mcu.sh" || echo "bench: FAILED tools/bench_mcu.sh"
# LAMMPS on the same machine in the same run (skipped where it is missing).
"$(dirname "$0")/bench_lammps.sh" "$tmp/bench.out" || echo "bench: FAILED tools/bench_lammps.sh"
# A test series on one and on two cores (docs/series.md).
"$(dirname "$0")/bench_series.sh" || echo "bench: FAILED tools/bench_series.sh"
if ! command -v valgrind >/dev/null 2>&1; then
    echo "bench: SKIP instruction counts: valgrind not installed (apt-get install valgrind)"
    exit 0
fi
# Instructions per 1 kHz tick, callgrind: ctl_tick with everything it calls,
# except the HAL calls it makes (the simulator's CAN plumbing, which a board
# does in peripherals): entering one toggles collection off, leaving it on.
# They are named one by one: hal_sim_tick runs outside ctl_tick and must not
# toggle collection on there.
instr_per_tick() { # FUNCTION NAME [extra toggles...]
    fn=$1; name=$2; shift 2
    ticks=$(valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$name" --collect-atstart=no \
        --toggle-collect="$fn" "$@" build/bench/bench_run --once 2>/dev/null | awk '/^ticks/ {print $2}')
    ir=$(awk '/^(summary|totals):/ {print $2; exit}' "$tmp/cg.$name")
    if [ -n "$ticks" ] && [ -n "$ir" ] && [ "$ticks" -gt 0 ]; then
        echo "bench: $name $(awk -v i="$ir" -v t="$ticks" 'BEGIN {printf "%.0f", i / t}') instructions"
    else
        echo "bench: FAILED $name"
    fi
}
hal_calls=""
for f in hal_ticks hal_sample_read hal_drive_write hal_peer_silence_ticks hal_can_send hal_can_receive; do
    hal_calls="$hal_calls --toggle-collect=$f"
done
# shellcheck disable=SC2086
instr_per_tick ctl_tick firmware_instructions_per_tick $hal_calls
instr_per_tick run_tick lockstep_instructions_per_tick
instr_per_tick analysis_sample analysis_instructions_per_tick # per tick of the whole run; it runs in PULL only

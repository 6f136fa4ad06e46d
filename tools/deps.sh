#!/bin/sh
# deps.sh - install the Debian packages that build, run and test the project.
# Quiet and quick when everything is there; needs root (or sudo) otherwise.
set -eu
need=""
have() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q 'install ok installed'; }
# Required: compiler, CMocka (unit tests), libcsv (every CSV file), libmsgpack
# (the python-can compatible UDP transport, hal/can_udp.c).
for p in gcc make libcmocka-dev libcsv-dev libmsgpack-dev; do have "$p" || need="$need $p"; done
# Optional extras: each test that uses one skips with a message where it is missing.
#   gcc-arm-none-eabi + libnewlib-arm-none-eabi: the Cortex-M build of firmware/
#   gnuplot-nox: report.pdf and plot.png of a run (its cairo terminals pdfcairo, pngcairo)
#   poppler-utils: pdfinfo and pdftotext read report.pdf back (tests/integration/test_report_page.sh)
#   valgrind: instruction counts in make bench
#   can-utils: log2asc/canplayer read the CAN log back
#   user-mode-linux + busybox-static: the guest with real SocketCAN (tools/uml)
#   tmux: drives the interactive console by keys (tests/interop/test_console_tmux.sh)
#   python3-can + python3-msgpack: the independent peer of the UDP transport
#   python3-canmatrix: a second reader of docs/tensile.dbc (tests/interop/test_dbc_canmatrix.sh)
#   lammps: the reference code beside the DEM in make bench (tools/bench_lammps.sh)
#   clang + libclang-rt-dev: the fuzz targets (fuzz/, libFuzzer) in make fuzz and make test
#   qemu-system-arm + python3-serial: the firmware on an emulated Cortex-M3 board
#     (make firmware-arm, tests/mcu/: lockstep, paced, python-can over SLCAN)
#   cppcheck: the static analysis in make test (tools/cppcheck.sh, docs/lint.md)
#   parallel: GNU parallel runs a series' emitted job list (tests/integration/test_series.sh, docs/series.md)
#   gcc-aarch64-linux-gnu + libc6-dev-arm64-cross (only recommended by the
#     compiler) + qemu-user + the arm64 runtime libraries: the aarch64 build
#     (tools/cross.mk) run under qemu-aarch64 (tests/cross/). The libraries
#     are Debian's own arm64 packages through multiarch (dpkg --add-architecture
#     arm64), beside the native ones; their headers are the native -dev packages'.
#     libc6:arm64 must have the native libc6's version, so apt may upgrade the
#     native libc6 with it (a stable update); libgomp1 is for -fopenmp.
optional="gcc-arm-none-eabi libnewlib-arm-none-eabi gnuplot-nox poppler-utils valgrind can-utils
          user-mode-linux busybox-static tmux python3-can python3-msgpack python3-canmatrix lammps clang libclang-rt-dev cppcheck
          qemu-system-arm python3-serial parallel
          gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user libc6:arm64 libcmocka0:arm64
          libcsv3:arm64 libmsgpackc2:arm64 libgomp1:arm64"
if [ "${TENSILE_DEPS:-all}" = all ]; then
    for p in $optional; do have "$p" || need="$need $p"; done
fi
[ -z "$need" ] && exit 0
echo "deps: installing$need"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
case "$need" in *:arm64*)
    dpkg --print-foreign-architectures | grep -qx arm64 || $SUDO dpkg --add-architecture arm64 ;;
esac
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $need >/dev/null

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
#   gnuplot-nox: the PNG plot of a run;  valgrind: instruction counts in make bench
#   can-utils: log2asc/canplayer read the CAN log back
#   user-mode-linux + busybox-static: the guest with real SocketCAN (tools/uml)
#   python3-can + python3-msgpack: the independent peer of the UDP transport
#   lammps: the reference code beside the DEM in make bench (tools/bench_lammps.sh)
optional="gcc-arm-none-eabi libnewlib-arm-none-eabi gnuplot-nox valgrind can-utils
          user-mode-linux busybox-static python3-can python3-msgpack lammps"
if [ "${TENSILE_DEPS:-all}" = all ]; then
    for p in $optional; do have "$p" || need="$need $p"; done
fi
[ -z "$need" ] && exit 0
echo "deps: installing$need"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $need >/dev/null

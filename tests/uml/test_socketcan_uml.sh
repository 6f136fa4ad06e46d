#!/bin/sh
# test_socketcan_uml.sh - the SocketCAN port for real: test_can_socketcan's vcan
# tests (two processes, filters, error frames and bus state, kernel drops) run
# in a User-Mode-Linux guest on vcan0. Skips (77) where no guest can run.
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_socketcan_uml: SKIP under make SAN=1: paced on the wall clock (or in a UML guest), and the sanitizers' slowdown is not the machine's"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
bin=build/tests/unit/hal/test_can_socketcan
[ -x "$bin" ] || make -s "$bin" >/dev/null || exit 1
# TENSILE_VCAN makes the binary fail, not skip, when vcan0 cannot be opened.
exec tools/uml/run.sh -t 60 -e TENSILE_VCAN=vcan0 -- "$bin"

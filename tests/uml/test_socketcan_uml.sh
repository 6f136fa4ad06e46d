#!/bin/sh
# test_socketcan_uml.sh - the SocketCAN port for real: test_can_socketcan's vcan
# tests (two processes, filters, error frames and bus state, kernel drops) run
# in a User-Mode-Linux guest on vcan0. Skips (77) where no guest can run.
set -u
cd "$(dirname "$0")/../.." || exit 1
bin=build/tests/unit/hal/test_can_socketcan
[ -x "$bin" ] || make -s "$bin" >/dev/null || exit 1
# TENSILE_VCAN makes the binary fail, not skip, when vcan0 cannot be opened.
exec tools/uml/run.sh -t 60 -e TENSILE_VCAN=vcan0 -- "$bin"

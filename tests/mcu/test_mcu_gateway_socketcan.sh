#!/bin/sh
# test_mcu_gateway_socketcan.sh - tensile gateway puts the emulated board on
# real SocketCAN: vcan0 in a User-Mode-Linux guest (tools/uml/run.sh), where
# can-utils' candump and cansend talk to it (tests/mcu/gateway_socketcan_guest.sh).
set -u
cd "$(dirname "$0")/../.." || exit 1
if nm build/tensile 2>/dev/null | grep -q __asan_init; then
    echo "SKIP under make SAN=1: the UML guest, as the other UML tests"
    exit 77
fi
. tests/mcu/mcu_common.sh
for tool in candump cansend; do
    command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: $tool not installed (apt-get install can-utils)"; exit 77; }
done
tools/uml/run.sh --check || exit 77
tools/uml/run.sh -t 90 bash tests/mcu/gateway_socketcan_guest.sh

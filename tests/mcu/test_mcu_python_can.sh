#!/bin/sh
# test_mcu_python_can.sh - python-can opens the emulated board's serial line
# with its `slcan` interface (the board paced by SysTick on qemu's clock,
# its UART on a pty) and reads its heartbeat and telemetry, sends it SDO and
# NMT commands, and throws corrupted SLCAN lines at it (tests/mcu/board_pycan.py).
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/mcu/mcu_common.sh
PY=/usr/bin/python3
if ! $PY -c 'import can, serial' 2>/dev/null; then
    echo "SKIP: python-can or pyserial missing for $PY (apt-get install python3-can python3-serial)"
    exit 77
fi
tmp=$(mktemp -d)
qemu-system-arm -M mps2-an385 -display none -monitor none -serial pty \
    -semihosting-config enable=on,target=native -kernel "$ELF" >"$tmp/qemu.log" 2>&1 </dev/null &
qemu=$!
trap 'kill $qemu 2>/dev/null; wait $qemu 2>/dev/null; rm -rf "$tmp"' EXIT
pty=""
for _ in $(seq 50); do
    pty=$(sed -n 's|.*\(/dev/pts/[0-9]*\).*|\1|p' "$tmp/qemu.log" | head -n 1)
    [ -n "$pty" ] && break
    sleep 0.1
done
if [ -z "$pty" ]; then
    echo "FAIL: qemu gave no pty"; cat "$tmp/qemu.log"; exit 1
fi
echo "board's serial line: $pty"
timeout 60 $PY tests/mcu/board_pycan.py "$pty"

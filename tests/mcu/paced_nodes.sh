#!/bin/sh
# paced_nodes.sh - one whole test with the emulated board as the controller,
# paced by its SysTick on qemu's clock: plant, qemu (the board's UART on a
# unix socket), tensile gateway (that socket onto BUS), console.
#   tests/mcu/paced_nodes.sh TENSILE ELF BUS OUTDIR [TEST-OPTION]...
# TEST-OPTIONs go to the plant and the console. Each node's report lands in
# OUTDIR/{plant,gateway,console,qemu}.txt. Exit status: the console's.
set -u
tensile=$1 elf=$2 bus=$3 out=$4
shift 4
mkdir -p "$out"
"$tensile" plant --bus "$bus" --idle-exit 1 ${PLANT_RATE:+--rate "$PLANT_RATE"} "$@" >"$out/plant.txt" 2>&1 &
plant=$!
sleep 0.3 # the plant has joined the bus before the first SYNC
sock="$out/board.sock"
qemu-system-arm -M mps2-an385 -display none -monitor none -serial "unix:$sock,server=on,wait=off" \
    -semihosting-config enable=on,target=native -kernel "$elf" >"$out/qemu.txt" 2>&1 </dev/null &
qemu=$!
"$tensile" gateway --serial "unix:$sock" --bus "$bus" ${GATEWAY_OPTS:-} >"$out/gateway.txt" 2>&1 &
gateway=$!
"$tensile" console --bus "$bus" --out "$out" --quiet "$@" >"$out/console.txt" 2>&1 &
console=$!
wait "$console"
rc=$?
kill -TERM "$gateway" 2>/dev/null
wait "$gateway"
kill -TERM "$qemu" 2>/dev/null
wait "$qemu" 2>/dev/null
( sleep 5; kill -TERM "$plant" 2>/dev/null ) &
stopper=$!
wait "$plant"
kill "$stopper" 2>/dev/null
exit $rc

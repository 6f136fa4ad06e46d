#!/bin/sh
# test_udp_hostile.sh - a paced three-process test (plant, firmware paced at
# 1 kHz, console, over UDP in a private network namespace) while a stranger on
# the multicast group sends 100 hostile datagrams a second (msgpack allocation
# bombs, headers promising 4 GiB, random bytes, a 64-byte "frame", 65 kB of
# zeros: tests/interop/hostile_udp.py): the test completes with the lockstep
# run's results, every node counts the datagrams it refused, and the firmware
# loses no tick to them: no refused datagram holds a node for more than
# 250 us of the 1 000 us tick (docs/transports.md, "Hostile datagrams").
set -u
if nm "${TENSILE:-build/tensile}" 2>/dev/null | grep -q __asan_init; then
    echo "test_udp_hostile: SKIP under make SAN=1: paced on the wall clock"
    exit 77
fi
cd "$(dirname "$0")/../.." || exit 1
T=${TENSILE:-build/tensile}
[ -x "$T" ] || { echo "test_udp_hostile: $T not built (make)"; exit 1; }
command -v python3 >/dev/null 2>&1 || { echo "test_udp_hostile: SKIP: no python3"; exit 77; }
unshare --net -- true 2>/dev/null || { echo "test_udp_hostile: SKIP: no network namespace (needs root)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { what=$1; shift; if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi; }
opts="--specimen elastic --set load_cell_capacity_n=100"
# shellcheck disable=SC2086
"$T" run --quiet --no-plot --out "$tmp/lockstep" $opts
# One namespace for all: the nodes and the stranger, who starts with them and
# stops after 12 s (the test takes about 11 s of machine time).
cat >"$tmp/both.sh" <<EOS
python3 tests/interop/hostile_udp.py 239.74.163.2 43113 100 12 fuzz/corpus/fuzz_udp/* >"$tmp/hostile.txt" 2>&1 &
h=\$!
tests/interop/nodes.sh "$T" udp "$tmp/udp" -- $opts
rc=\$?
wait \$h
exit \$rc
EOS
tests/interop/netns.sh sh "$tmp/both.sh"
rc=$?
[ $rc -eq 77 ] && exit 77
cat "$tmp/hostile.txt"
for n in plant firmware console; do grep -E "missed_ticks|tick_lateness|bad_datagrams|refused_decode|state|fault" "$tmp/udp/$n.txt" | sed 's/^/  /'; done
check "the test completes under the hostile traffic (exit $rc)" [ $rc -eq 0 ]
check "results match the lockstep run" tests/interop/compare_results.sh "$tmp/lockstep/results.csv" "$tmp/udp/results.csv"
sent=$(sed -n 's/^hostile_udp: sent \([0-9]*\) .*/\1/p' "$tmp/hostile.txt")
check "about 100 datagrams a second were sent (${sent:-none})" [ "${sent:-0}" -ge 900 ]
# Each node refused what it could not take (a random datagram may decode as a
# frame of some id: every other one is refused, and counted).
for n in plant firmware console; do
    bad=$(sed -n "s/^$n: udp_bad_datagrams \([0-9]*\).*/\1/p" "$tmp/udp/$n.txt")
    check "$n refused and counted the hostile datagrams (${bad:-none} of ${sent:-0})" \
        [ "${bad:-0}" -ge $(( ${sent:-0} / 2 )) ]
done
# No tick lost to them: the longest a refused datagram held any node (its
# decode, measured in the node) is far below the 1 ms tick. The missed ticks
# are printed too; on a loaded machine a clean run misses some as well
# (scheduling), so they are not what is compared.
for n in plant firmware console; do
    us=$(sed -n "s/^$n: udp_refused_decode_max \([0-9.]*\) us/\1/p" "$tmp/udp/$n.txt")
    check "$n: a refused datagram held it ${us:-?} us at most (< 250 us)" \
        awk -v u="${us:-1e9}" 'BEGIN { exit !(u < 250) }'
done
missed=$(sed -n 's/^firmware: missed_ticks \([0-9]*\).*/\1/p' "$tmp/udp/firmware.txt")
echo "note: firmware missed_ticks ${missed:-?} (scheduling of this machine included)"
exit $fail

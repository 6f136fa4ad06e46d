#!/bin/sh
# run_tests.sh - run every test binary and every tests/**/test_*.sh script,
# then print one closing line: "N passed, N failed, N skipped".
# A script that exits 77 is skipped (it prints why), as with automake; the
# tests a CMocka binary skips itself (a SIMD path this processor lacks, say)
# are added to the skipped count too.
set -u
passed=0; failed=0; skipped=0; failures=""
out=$(mktemp)
trap 'rm -f "$out"' EXIT
run_one() {
    name=$1; shift
    printf '=== %s\n' "$name"
    "$@" >"$out" 2>&1
    rc=$?
    cat "$out"
    inner=$(sed -n 's/^\[  SKIPPED \] \([0-9][0-9]*\) test(s).*/\1/p' "$out" | tail -n 1)
    skipped=$((skipped + ${inner:-0}))
    if [ $rc -eq 0 ]; then passed=$((passed + 1))
    elif [ $rc -eq 77 ]; then skipped=$((skipped + 1)); printf 'SKIPPED: %s\n' "$name"
    else failed=$((failed + 1)); failures="$failures $name"; printf 'FAILED: %s (exit %d)\n' "$name" $rc
    fi
}
for t in "$@"; do run_one "$t" "$t"; done
run_one check-firmware make -s check-firmware
for s in $(find tests -name 'test_*.sh' | sort); do run_one "$s" sh "$s"; done
echo
[ -n "$failures" ] && echo "failed:$failures"
echo "$passed passed, $failed failed, $skipped skipped"
[ $failed -eq 0 ]

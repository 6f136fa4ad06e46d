#!/bin/sh
# test_lint.sh - the tree is clean under cppcheck's configuration
# (tools/cppcheck.sh, docs/lint.md), and that configuration does find a bug:
# a planted uninitialised read and a planted NULL dereference must be
# reported. Skips (77) without cppcheck (apt-get install cppcheck).
set -u
cd "$(dirname "$0")/../.." || exit 1
command -v cppcheck >/dev/null 2>&1 || { echo "test_lint: SKIP: cppcheck not installed (apt-get install cppcheck)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
# 1. The check can fail: two bugs it must see, under the same options.
cat >"$tmp/planted.c" <<'C'
/* planted.c - two bugs for test_lint.sh */
#include <stddef.h>
int planted_uninit(int c)
{
    int x;
    if (c)
        x = 1;
    return x;
}
int planted_null(void)
{
    int *p = NULL;
    return *p;
}
C
sh tools/cppcheck.sh "$tmp/planted.c" >"$tmp/planted.out" 2>&1
rc=$?
if [ $rc -ne 1 ] || ! grep -q 'planted.c:8:.*\[uninitvar\]' "$tmp/planted.out" ||
    ! grep -q 'planted.c:13:.*\[nullPointer\]' "$tmp/planted.out"; then
    echo "test_lint: FAIL: the planted bugs were not both reported (exit $rc):"; cat "$tmp/planted.out"
    fails=$((fails + 1))
fi
# 2. The tree: no finding but the listed false positives (and the pending ones,
# printed).
start=$(date +%s)
sh tools/cppcheck.sh || { echo "test_lint: FAIL: cppcheck findings above (fix them; a false positive goes into tools/cppcheck.supp with its reason)"; fails=$((fails + 1)); }
echo "test_lint: cppcheck $(cppcheck --version | sed 's/^Cppcheck //') on the tree in $(($(date +%s) - start)) s"
[ $fails -eq 0 ]

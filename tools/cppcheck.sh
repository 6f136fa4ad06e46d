#!/bin/sh
# cppcheck.sh - the static analysis of the tree (cppcheck 2.10), run by
# tests/integration/test_lint.sh in make test; docs/lint.md says what and why.
#
# Usage: tools/cppcheck.sh [PATH...]   (exit 0 clean, 1 findings, 77 no cppcheck)
#   without PATHs the folders below; with them only those (test_lint.sh's
#   planted bug).
# Checks every C file of the folders below with the build's own defines (C11,
# POSIX, x86-64 with gcc's OpenMP: the configuration make builds, not every
# #ifdef's), at the levels warning, style, performance and portability.
# tools/cppcheck.supp lists the false positives, each with its reason;
# tools/cppcheck-pending.txt the real findings left to the owner of a file
# under other work, printed on every run as "pending" and not failed on.
set -u
cd "$(dirname "$0")/.." || exit 1
command -v cppcheck >/dev/null 2>&1 || { echo "cppcheck: not installed (apt-get install cppcheck)"; exit 77; }
dirs="firmware hal proto lib dem_core host fuzz tests"
[ $# -gt 0 ] && dirs="$*"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# -j: cppcheck's own processes, one per core; --error-exitcode is not used, the
# output is the verdict (so that the pending list can be told apart).
cppcheck -q -j "$(nproc 2>/dev/null || echo 2)" --std=c11 --platform=unix64 --library=posix \
    --enable=warning,style,performance,portability --inline-suppr \
    -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -D_OPENMP=201511 -D__x86_64__ -D__GNUC__ \
    --suppress=missingIncludeSystem --suppressions-list=tools/cppcheck.supp \
    --template='{file}:{line}:{column}: {severity}: {message} [{id}]' $dirs >"$out" 2>&1
rc=$?
[ $rc -eq 0 ] || { cat "$out"; echo "cppcheck: failed to run (exit $rc)"; exit 1; }
# Each finding is one line FILE:LINE:COL: SEVERITY: MESSAGE [ID] (the template);
# the lines of code cppcheck prints under it are dropped.
awk -v pending=tools/cppcheck-pending.txt '
    BEGIN { while ((getline l < pending) > 0) if (l !~ /^#/ && l ~ /:/) want[l] = 1 }
    /^[^ ].*:[0-9]+:[0-9]+: [a-z]+: .*\[[A-Za-z0-9_]+\]$/ {
        id = $NF; gsub(/[][]/, "", id); file = $0; sub(/:.*/, "", file)
        if ((id ":" file) in want) { print "pending: " $0; np++ } else { print; nf++ }
    }
    END {
        if (np) printf "cppcheck: %d pending in files under other work (tools/cppcheck-pending.txt)\n", np
        if (nf) { printf "cppcheck: %d finding(s)\n", nf; exit 1 }
    }' "$out" || exit 1
echo "cppcheck: clean ($dirs)"

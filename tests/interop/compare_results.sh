#!/bin/sh
# compare_results.sh - two results.csv files give the same test, within the
# load cell's noise: every result valid in both lies within a relative
# tolerance (default 1 %; the noise moves them by about 0.3 % from seed to
# seed), and the results every completed test has (peak, strength, break,
# test time) are valid in both. A result whose detection the noise can tip
# either way (a yield point, a toe on a straight curve) may be valid in one
# only: that is printed, not failed. NAME=REL gives one result a tolerance of
# its own (a result the specimen makes more sensitive than the rest).
#   tests/interop/compare_results.sh REFERENCE.csv OTHER.csv [REL] [NAME=REL]...
set -u
[ $# -ge 2 ] || { echo "usage: $0 REFERENCE.csv OTHER.csv [REL] [NAME=REL]..." >&2; exit 2; }
ref=$1 other=$2
shift 2
rel=0.01
case "${1:-}" in *=*|"") ;; *) rel=$1; shift ;; esac
awk -F, -v rel="$rel" -v own="$*" '
    BEGIN {
        split("peak_force tensile_strength strain_at_break elongation_at_break force_at_break test_time", c, " ")
        for (i in c) core[c[i]] = 1
        n_own = split(own, o, " ")
        for (i = 1; i <= n_own; i++) { split(o[i], kv, "="); tol[kv[1]] = kv[2] }
    }
    FNR == 1 { next }                       # header
    NR == FNR { ref[$1] = $2; refvalid[$1] = $5; n++; next }
    {
        seen++
        if (!($1 in ref)) { printf "compare: %s not in the reference\n", $1; bad++; next }
        if ($5 != refvalid[$1]) {
            printf "compare: %-22s valid %s, reference %s%s\n", $1, $5, refvalid[$1], ($1 in core) ? "  <-- must be valid" : " (noise-dependent detection)"
            if ($1 in core) bad++
            next
        }
        if ($5 != 1) next
        d = $2 - ref[$1]; if (d < 0) d = -d
        m = ref[$1]; if (m < 0) m = -m
        r = ($1 in tol) ? tol[$1] : rel
        ok = d <= r * m
        pct = (m > 0) ? 100 * d / m : 0
        printf "compare: %-22s %14s %14s %8.3f %%%s%s\n", $1, ref[$1], $2, pct, (($1 in tol) ? sprintf(" (of %g %%)", 100 * r) : ""), (ok ? "" : "  <-- too far")
        if (!ok) bad++
    }
    END {
        if (seen != n) { printf "compare: %d results, reference has %d\n", seen, n; bad++ }
        for (k in core) if (!(k in ref) || refvalid[k] != 1) { printf "compare: reference lacks %s\n", k; bad++ }
        exit bad > 0
    }' "$ref" "$other"

#!/bin/sh
# test_report_page.sh - the report a lab files (host/console/report_page.c):
# the data behind the charts are the test's results (the modulus line's slope
# is the reported modulus, over the method's window and on the curve; the
# yield, peak and break marks at the reported values), the page's text is
# report.txt; report.pdf has one page with that text on it, plot.png is a PNG;
# user text reaches gnuplot only as data; no gnuplot, or one without cairo,
# is said and writes neither. Exit 77 (skipped) where gnuplot or its cairo
# terminals are missing, after the checks that need neither.
set -u
T=build/tensile
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
ok() { echo "ok: $1"; }
fail() { echo "FAIL: $1"; fails=$((fails + 1)); }
check() { # DESCRIPTION COMMAND...: the command must succeed
    desc=$1; shift
    if "$@"; then ok "$desc"; else fail "$desc"; fi
}

have_cairo=0
if command -v gnuplot >/dev/null 2>&1; then
    terms=$(gnuplot -e 'set terminal' 2>&1)
    case $terms in *pdfcairo*pngcairo* | *pngcairo*pdfcairo*) have_cairo=1 ;; esac
fi

# runs: the chord (elastic), the regression (DEM: a yield), the force window, the auto segment
run() { # NAME ARGS...: exit 0, or 1 for the fault
    name=$1; shift
    $T run --out "$tmp/$name" "$@" >"$tmp/$name.stdout" 2>"$tmp/$name.stderr"
    rc=$?
    if [ $rc -gt 1 ] || { [ $rc -eq 1 ] && [ "$name" != fault ]; }; then fail "run $name: $* exited $rc"; cat "$tmp/$name.stderr"; fi
}
run chord --specimen elastic
run regression --set modulus_method=2
run force_window --specimen elastic --set modulus_method=4 --set modulus_force_lo_n=2 --set modulus_force_hi_n=6
run auto_segment --specimen elastic --set modulus_method=3
run fault --specimen elastic --set fault_estop_at_s=2 # exit 1, a report all the same
for f in report.gp plot_modulus.csv plot_marks.csv plot_report.csv; do
    check "$f written with the test" test -s "$tmp/chord/$f"
done
check "no part file left" sh -c "! ls -a '$tmp/chord' | grep -q part"
check "--no-plot: no page, no data behind it" sh -c \
    "$T run --quiet --no-plot --specimen elastic --out '$tmp/np' && ! ls '$tmp/np' | grep -Eq 'plot|report.(gp|pdf)'"

# The data behind the charts against results.csv and curve.csv, read by
# Python's csv module (an outside reader of libcsv's quoting).
if command -v python3 >/dev/null; then
    for name in chord regression force_window auto_segment; do
        if python3 - "$tmp/$name" "$name" <<'EOF'; then ok "$name: modulus line, marks and text are the test's"; else fail "$name: the page's data"; fi
import csv, sys
d, name = sys.argv[1], sys.argv[2]
rows = lambda f: list(csv.DictReader(open(d + "/" + f, newline="")))
res = {r["name"]: r for r in rows("results.csv")}
val = lambda k: float(res[k]["value"])
problems = []
def near(what, got, want, tol):
    if abs(got - want) > tol:
        problems.append("%s: %.7g, expected %.7g (+/- %g)" % (what, got, want, tol))
# the specimen of the runs: 5 x 2 mm neck, 50 mm gauge, unless set
area, gauge = 10.0, 50.0
zero = val("toe_offset") if "zero of every strain" in res["toe_offset"]["note"] else 0.0
E = val("modulus")
line = rows("plot_modulus.csv")
window = [r for r in line if r["part"] == "window"]
full = [r for r in line if r["part"] == "line"]
method = res["modulus"]["method"]
if len(full) != 2 or len(window) != (0 if method == "auto_segment" else 2):
    problems.append("%d window and %d line rows for %s" % (len(window), len(full), method))
for part, pts in (("window", window), ("line", full)):
    if len(pts) != 2:
        continue
    a, b = [{k: float(v) for k, v in p.items() if k not in ("part", "label")} for p in pts]
    # slope in both views: N/mm * gauge / area, and MPa per % * 100
    near(part + " slope (force-extension) as E", (b["force_n"] - a["force_n"]) / (b["extension_mm"] - a["extension_mm"]) * gauge / area, E, 2e-3 * E)
    near(part + " slope (stress-strain) as E", (b["stress_mpa"] - a["stress_mpa"]) / (b["strain_pct"] - a["strain_pct"]) * 100, E, 2e-3 * E)
    for p in (a, b):  # both views, one point
        near(part + " strain from extension", 100 * (p["extension_mm"] - zero) / gauge, p["strain_pct"], 2e-5)
        near(part + " stress from force", p["force_n"] / area, p["stress_mpa"], 2e-5)
    if part == "window" and method in ("chord", "regression"):
        near("window's lower strain", a["strain_pct"], 0.05, 1e-9)
        near("window's upper strain", b["strain_pct"], 0.25, 1e-9)
    if part == "window" and method == "force_window":
        if not (1.9 < a["force_n"] < 2.3 and 5.7 < b["force_n"] < 6.1):
            problems.append("force window %.3f..%.3f N, set 2..6 N" % (a["force_n"], b["force_n"]))
    if part == "line":
        near("line from zero force", a["force_n"], 0.0, 1e-4)
    # the line is on the curve where its method puts it: a chord at its
    # window's upper end (at the lower one too without a toe compensated),
    # a fit at its window's middle (at the upper end where the toe's
    # compensated: the lower part is read on the toe replaced by a line), the
    # auto segment's line at its middle
    if (part == "window") != (method != "auto_segment"):
        continue
    middle = {k: (a[k] + b[k]) / 2 for k in a}
    if method == "chord" and zero:
        # the compensated chord's line meets zero stress at the zero of the strains
        near("compensated chord's stress at zero strain", b["stress_mpa"] - E * b["strain_pct"] / 100, 0, 0.02 * b["stress_mpa"])
    if method == "chord":
        at = [b] if zero else [a, b]
    elif method == "auto_segment":
        at = [middle]
    else:
        at = [b] if zero else [middle]
    curve = [(float(r["extension_mm"]), float(r["force_n"])) for r in rows("curve.csv") if r["state"] == "pull"]
    peak_i = max(range(len(curve)), key=lambda i: curve[i][1])
    for p in at:
        near_pts = [f for x, f in curve[:peak_i] if abs(x - p["extension_mm"]) < 0.005]
        if not near_pts:
            problems.append("no curve point near %.4f mm" % p["extension_mm"])
        else:
            near("curve force by the line at %.4f mm" % p["extension_mm"], sum(near_pts) / len(near_pts), p["force_n"], 0.03 * p["force_n"] + 0.05)
# marks: at the reported values
marks = {r["name"]: r for r in rows("plot_marks.csv")}
for mark, force, elong, strain in (("peak", "peak_force", "elongation_at_peak", None),
                                   ("break", "force_at_break", "elongation_at_break", "strain_at_break"),
                                   ("yield", "force_at_yield", "elongation_at_yield", "strain_at_yield")):
    valid = res[force]["valid"] == "1" and res[elong]["valid"] == "1"
    if not valid:
        if mark in marks:
            problems.append("a %s mark without a valid %s" % (mark, force))
        continue
    if mark not in marks:
        problems.append("no %s mark" % mark)
        continue
    m = marks[mark]
    near(mark + " force", float(m["force_n"]), val(force), 5e-4)
    near(mark + " extension - zero", float(m["extension_mm"]) - zero, val(elong), 2e-6)
    if strain:
        near(mark + " strain", float(m["strain_pct"]), val(strain), 1.5e-4)
    if ("%.3f N" % val(force)) not in m["label"]:
        problems.append("%s label '%s' lacks the force" % (mark, m["label"]))
if name == "regression" and "yield" not in marks:
    problems.append("the DEM's yield is not marked")
# the page's text is report.txt: its lines, wrapped at 160 characters
text = [r["text"] for r in rows("plot_report.csv")]
if [r["line"] for r in rows("plot_report.csv")] != [str(i + 1) for i in range(len(text))]:
    problems.append("plot_report.csv's lines are not numbered 1..n")
if max(len(t) for t in text) > 160:
    problems.append("a page line longer than 160 characters")
report = open(d + "/report.txt").read().split("\n")
words = lambda lines: " ".join(" ".join(lines).split())
if words(report[3:]) != words(text):
    problems.append("the page's text is not report.txt's")
if text[0] != report[3] or not any(t.startswith("                test method") or t.startswith("test method     ") for t in text):
    problems.append("the page's first line is not report.txt's first after its title")
for p in problems:
    print("  " + p)
sys.exit(1 if problems else 0)
EOF
    done
else
    echo "skip: no python3: the page's data are not checked"
fi
check "fault: a page without marks or modulus line (header rows only)" sh -c \
    "[ \$(wc -l <'$tmp/fault/plot_marks.csv') -eq 1 ] && [ \$(wc -l <'$tmp/fault/plot_modulus.csv') -eq 1 ]"

# no gnuplot on the PATH, and a gnuplot without cairo (its script exits 3)
mkdir -p "$tmp/bin"
printf '#!/bin/sh\nexit 3\n' >"$tmp/bin/gnuplot"
chmod +x "$tmp/bin/gnuplot"
check "no gnuplot: said, no report.pdf or plot.png, the rest written, exit 0" sh -c \
    "PATH=/nonexistent $T run --specimen elastic --out '$tmp/ng' 2>'$tmp/ng.err' >/dev/null &&
     grep -q 'gnuplot not installed: no report.pdf, no plot.png' '$tmp/ng.err' &&
     [ ! -e '$tmp/ng/report.pdf' ] && [ ! -e '$tmp/ng/plot.png' ] && [ -s '$tmp/ng/plot_modulus.csv' ] &&
     ! ls -a '$tmp/ng' | grep -q part"
check "no cairo terminal: said, no report.pdf or plot.png" sh -c \
    "PATH='$tmp/bin' $T run --specimen elastic --out '$tmp/nc' 2>'$tmp/nc.err' >/dev/null &&
     grep -q 'no cairo terminal (pdfcairo, pngcairo)' '$tmp/nc.err' && [ ! -e '$tmp/nc/report.pdf' ] &&
     ! ls -a '$tmp/nc' | grep -q part"

if [ "$have_cairo" -ne 1 ]; then
    echo "skip: gnuplot or its cairo terminals (pdfcairo, pngcairo) missing: report.pdf and plot.png not checked" \
         "(apt-get install gnuplot-nox)"
    echo "test_report_page: $fails failed"
    [ "$fails" -eq 0 ] || exit 1
    exit 77
fi

for name in chord regression force_window auto_segment fault; do
    pdf=$tmp/$name/report.pdf png=$tmp/$name/plot.png
    if [ ! -s "$pdf" ] || [ ! -s "$png" ]; then fail "$name: report.pdf or plot.png missing"; cat "$tmp/$name.stderr"; continue; fi
    # one page: pdfinfo where poppler-utils is installed, and the page objects in the file
    pages=$(grep -a -c '/Type */Page[^s]' "$pdf")
    if command -v pdfinfo >/dev/null; then pages_info=$(pdfinfo "$pdf" | sed -n 's/^Pages: *//p'); else pages_info=$pages; fi
    if [ "$pages" -eq 1 ] && [ "$pages_info" -eq 1 ]; then ok "$name: report.pdf has one page"; else fail "$name: report.pdf has $pages ($pages_info) pages"; fi
    # a PNG: the signature, then IHDR's width and height (1500 x 620)
    sig=$(od -An -tx1 -N8 "$png" | tr -d ' \n')
    size=$(od -An -tu1 -j16 -N8 "$png" | awk '{ print $3 * 256 + $4 "x" $7 * 256 + $8 }')
    if [ "$sig" = 89504e470d0a1a0a ] && [ "$size" = 1500x620 ]; then ok "$name: plot.png is a 1500x620 PNG"
    else fail "$name: plot.png: signature $sig, size $size"; fi
done
if command -v pdftotext >/dev/null; then
    pdftotext -layout "$tmp/regression/report.pdf" - | tr -s ' ' >"$tmp/page.txt"
    missing=""
    for want in "Tensile test report" "force - extension" "stress - strain" "specimen        dem, seed 1" \
                "test method     none loaded: the defaults" "machine         tensile" "peak_force" "modulus_regression" \
                "E = $(grep '^modulus,' "$tmp/regression/results.csv" | cut -d, -f2) MPa (regression)" \
                "peak $(grep '^peak_force,' "$tmp/regression/results.csv" | cut -d, -f2) N"; do
        grep -qF "$(echo "$want" | tr -s ' ')" "$tmp/page.txt" || missing="$missing [$want]"
    done
    check "the PDF's text has the charts' titles and labels and report.txt (missing:$missing)" [ -z "$missing" ]
else
    echo "skip: no pdftotext (poppler-utils): the PDF's text is not read"
fi

# user text is data: a specimen file whose name has quotes, a backtick command and a dollar
weird="$tmp/we'ird \"name\" \`touch pwned\` \$(touch pwned2).csv"
cp tests/golden/curve_in.csv "$weird"
check "a run on a file with quotes and backticks in its name" $T run --quiet --specimen "csv:$weird" --out "$tmp/w"
check "gnuplot drew its page" test -s "$tmp/w/report.pdf"
check "nothing in the name was run" sh -c \
    "for d in '$tmp' '$tmp/w' .; do [ ! -e \"\$d/pwned\" ] && [ ! -e \"\$d/pwned2\" ] || exit 1; done"
check "the name is on the page as written" python3 -c "
import csv, sys
sys.exit(0 if any(sys.argv[1] in r['text'] for r in csv.DictReader(open(sys.argv[2]))) else 1)" "we'ird \"name\" \`touch" "$tmp/w/plot_report.csv"

# the kept script redraws the page by itself
check "gnuplot report.gp in the directory redraws report.pdf and plot.png" sh -c \
    "cd '$tmp/chord' && rm report.pdf plot.png && gnuplot report.gp 2>/dev/null && [ -s report.pdf ] && [ -s plot.png ]"

echo "test_report_page: $fails failed"
[ "$fails" -eq 0 ]

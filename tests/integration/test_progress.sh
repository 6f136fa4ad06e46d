#!/bin/sh
# test_progress.sh - the progress line of `tensile run` (host/cli/cli_progress.c):
# under a pseudo-terminal it is redrawn in place on stderr with machine time,
# state, force, strain, broken bonds (DEM) and the wall time left, its values
# those of the test (the force never above the reported peak, the time
# rising); it is erased at the end; and there is none of it with --quiet, or
# when stdout or stderr is a file or a pipe.
set -u
T=build/tensile
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
command -v python3 >/dev/null || { echo "skip: no python3 for the pseudo-terminal"; exit 77; }
fails=0
ok() { echo "ok: $1"; }
fail() { echo "FAIL: $1"; fails=$((fails + 1)); }

# under_pty WHICH OUT ARGS...: tensile ARGS with WHICH ("both", "stderr",
# "stdout") on a pseudo-terminal, the others to files; what the terminal got
# into OUT.tty, stdout to OUT.stdout, stderr to OUT.stderr when not a terminal.
under_pty() {
    which=$1; out=$2; shift 2
    python3 - "$which" "$out" "$T" "$@" <<'EOF'
import os, pty, subprocess, sys
which, out, argv = sys.argv[1], sys.argv[2], sys.argv[3:]
master, slave = pty.openpty()
files = {}
def target(name):
    if which in ("both", name):
        return slave
    files[name] = open(out + "." + name, "wb")
    return files[name]
p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=target("stdout"), stderr=target("stderr"))
os.close(slave)
got = b""
while True:
    try:
        chunk = os.read(master, 65536)
    except OSError:  # EIO: the child closed its end
        break
    if not chunk:
        break
    got += chunk
rc = p.wait()
open(out + ".tty", "wb").write(got)
sys.exit(rc)
EOF
}

# slow enough for a few redraws (0.1 s apart): the elastic specimen at 0.1 mm/min
slow="--specimen elastic --no-plot --set speed_mm_per_min=0.1"
if under_pty both "$tmp/a" run $slow --out "$tmp/a"; then ok "run under a terminal completes"; else fail "run under a terminal"; fi
python3 - "$tmp/a.tty" "$tmp/a/results.csv" <<'EOF' && ok "progress lines redrawn in place, values of the test" || fail "progress lines"
import re, sys
raw = open(sys.argv[1], "rb").read().decode()
peak = next(float(l.split(",")[1]) for l in open(sys.argv[2]) if l.startswith("peak_force,"))
pat = re.compile(r"\r *([0-9.]+) s (\w+) +force +(-?[0-9.]+) N  strain +(-?[0-9.]+) %  wall time left (~[0-9 mins]+|\?)\x1b\[K")
lines = pat.findall(raw)
problems = []
if len(lines) < 3:
    problems.append("only %d progress lines" % len(lines))
times = [float(l[0]) for l in lines]
if times != sorted(times) or len(set(times)) != len(times):
    problems.append("machine time not rising: %s" % times)
if any(float(l[2]) > peak + 0.01 for l in lines):
    problems.append("a force above the reported peak %.3f N" % peak)
if not any(l[1] == "pull" and float(l[2]) > 0.1 * peak and float(l[3]) > 0 for l in lines):
    problems.append("no line in the pull with force and strain")
if not any(l[4].startswith("~") for l in lines):
    problems.append("no estimate of the time left")
if "bonds broken" in raw:
    problems.append("bonds broken for a specimen without bonds")
if not raw.count("\r\x1b[K"):
    problems.append("the line is not erased at the end")
if "\n" in raw[:raw.find("Tensile test report")].replace("\r\n", ""):
    problems.append("a progress line ended with a newline (not redrawn in place)")
for p in problems:
    print("  " + p)
print("  %d lines, last: %s" % (len(lines), lines[-1] if lines else None))
sys.exit(1 if problems else 0)
EOF

# the DEM: broken bonds counted on the line
if under_pty both "$tmp/d" run --no-plot --out "$tmp/d"; then ok "DEM run under a terminal completes"; else fail "DEM run"; fi
if grep -aq "bonds broken [1-9]" "$tmp/d.tty"; then ok "the DEM's broken bonds are shown ($(grep -ao 'bonds broken [0-9]*' "$tmp/d.tty" | tail -1))"
else fail "no broken bonds on the DEM's progress line"; fi

# silent: --quiet, stdout not a terminal, stderr not a terminal, neither
under_pty both "$tmp/q" run $slow --quiet --out "$tmp/q"
if grep -aq "wall time left" "$tmp/q.tty"; then fail "--quiet still shows progress"; else ok "--quiet: no progress"; fi
under_pty stderr "$tmp/o" run $slow --out "$tmp/o"
if grep -aq "wall time left" "$tmp/o.tty" "$tmp/o.stdout"; then fail "progress with stdout in a file"
else ok "stdout not a terminal: no progress"; fi
under_pty stdout "$tmp/e" run $slow --out "$tmp/e"
if grep -aq "wall time left" "$tmp/e.tty" "$tmp/e.stderr"; then fail "progress with stderr in a file"
else ok "stderr not a terminal: no progress"; fi
$T run $slow --out "$tmp/p" 2>"$tmp/p.stderr" | cat >"$tmp/p.stdout"
if grep -aq "wall time left" "$tmp/p.stderr" || grep -q "$(printf '\r')" "$tmp/p.stderr"; then fail "progress into a pipe"
else ok "no terminal: no progress, no carriage return"; fi
# the files are the same with or without the progress line
if cmp -s "$tmp/a/curve.csv" "$tmp/o/curve.csv" && cmp -s "$tmp/a/report.txt" "$tmp/o/report.txt"; then
    ok "progress changes no file"
else fail "the files differ with the progress line"; fi

echo "test_progress: $fails failed"
[ "$fails" -eq 0 ]

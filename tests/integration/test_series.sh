#!/bin/sh
# test_series.sh - `tensile series` from the outside (docs/series.md): a
# moisture x variety series on the elastic specimen with its material
# scattered, run with -j 2; the statistics' verdicts (moisture significant,
# fresh stronger and less stiff, the dummy variety not); a resumed series
# reruns only what had not finished, and one stopped by SIGINT while a DEM
# specimen runs resumes where it stopped; the GNU parallel route and the Slurm
# script (each task run here as Slurm would, SLURM_ARRAY_TASK_ID set) collect
# to the same summary byte for byte; an L9 orthogonal design's range
# analysis; bad plans and material files are refused with their line, and
# leave nothing behind. Elastic specimens (a test takes milliseconds) but
# for the two DEM ones of the interruption (about 10 s in all).
set -u
T=$(pwd)/build/tensile
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fails=$((fails + 1)); }
check() { desc=$1; shift; if "$@"; then ok "$desc"; else bad "$desc"; fi; }
# field RESPONSE ANALYSIS TERM COLUMN: a value of anova.csv in $dir
field() { awk -F, -v r="$1" -v a="$2" -v t="$3" -v c="$4" '$1 == r && $2 == a && $3 == t { print $c }' "$dir/anova.csv"; }
mean() { awk -F, -v r="$1" -v g="$2" '$1 == r && $3 == g { print $(NF - 3) }' "$dir/summary.csv"; }

cat >"$tmp/el.plan" <<'PLAN'
# the paper's factors on the elastic specimen: the paper's fresh and dry means
specimen = elastic
replicates = 3
seed = 1
variability = 0.06
max_time = 60
factor moisture = fresh dry
level moisture fresh = specimen_modulus_mpa=60 specimen_strength_mpa=1.09
level moisture dry = specimen_modulus_mpa=120 specimen_strength_mpa=0.86
factor variety = SD9 SD12     # a dummy: no key, no effect
PLAN

# 1. -j 2
dir=$tmp/a
$T series "$tmp/el.plan" --out "$dir" -j 2 --no-plot >"$tmp/a.out" 2>"$tmp/a.err"
check "series -j 2 exits 0" [ $? -eq 0 ]
check "12 specimen directories" [ "$(ls "$dir/specimens" | grep -c '^s[0-9]*$')" -eq 12 ]
check "no .part left" [ "$(ls "$dir/specimens" | grep -c part)" -eq 0 ]
check "summary on stdout is summary.txt" cmp -s "$tmp/a.out" "$dir/summary.txt"
for r in tensile_strength modulus; do
    p=$(field $r oneway moisture 8); check "$r: moisture significant in the one-way ANOVA (p = $p)" awk -v p="$p" 'BEGIN { exit !(p < 0.05) }'
    p=$(field $r oneway variety 8); check "$r: the dummy variety not significant (p = $p)" awk -v p="$p" 'BEGIN { exit !(p > 0.05) }'
    p=$(field $r 'twoway:moisture*variety' moisture 8); check "$r: moisture significant in the two-way ANOVA (p = $p)" awk -v p="$p" 'BEGIN { exit !(p < 0.05) }'
    p=$(field $r 'twoway:moisture*variety' variety 8); check "$r: variety not, two-way (p = $p)" awk -v p="$p" 'BEGIN { exit !(p > 0.05) }'
    df=$(field $r 'twoway:moisture*variety' error 5); check "$r: two-way error df = 12 - 4 cells = 8" [ "$df" = 8 ]
done
fs=$(mean tensile_strength fresh/SD9); ds=$(mean tensile_strength dry/SD9)
fm=$(mean modulus fresh/SD9); dm=$(mean modulus dry/SD9)
check "fresh stronger ($fs MPa) than dry ($ds MPa)" awk -v a="$fs" -v b="$ds" 'BEGIN { exit !(a > b && a > 0.95 && a < 1.25 && b > 0.75 && b < 0.97) }'
check "fresh less stiff ($fm MPa) than dry ($dm MPa)" awk -v a="$fm" -v b="$dm" 'BEGIN { exit !(a < b && b > 1.8 * a) }'
# the scatter: drawn from each specimen's seed, within +/-3 cv, not all alike
check "variability: 12 different modulus factors within 1 +/- 0.18" awk -F, 'NR > 1 { f[$8] = 1; if ($8 < 0.82 || $8 > 1.18) bad = 1 } END { exit bad || length(f) != 12 }' "$dir/jobs.csv"
sd=$(awk -F, '$1 == "modulus" && $3 == "fresh/SD9" { print $(NF - 2) }' "$dir/summary.csv")
check "a group's modulus scatters (sd $sd MPa > 0)" awk -v s="$sd" 'BEGIN { exit !(s > 0.2) }'

# the plots (gnuplot): every curve, and the groups' means with error bars
if command -v gnuplot >/dev/null 2>&1; then
    $T series --collect "$dir" --quiet
    check "collect with plots exits 0" [ $? -eq 0 ]
    for png in curves.png groups.png; do
        check "$png is a PNG" sh -c "head -c 8 '$dir/$png' | od -An -c | grep -q 'P   N   G'"
    done
    check "series.gp plots every specimen's curve" [ "$(grep -c "curve.csv' skip 1" "$dir/series.gp")" -eq 12 ]
    check "groups.csv: 4 groups with mean and sd of both responses" sh -c "[ \$(tail -n +2 '$dir/groups.csv' | wc -l) -eq 4 ] && head -1 '$dir/groups.csv' | grep -q '^index,group,tensile_strength_mean,tensile_strength_sd,modulus_mean,modulus_sd$'"
else
    echo "skip: gnuplot not installed: no plots checked"
fi

# 2. resume: a finished specimen is not rerun; one lost (and one stopped,
# its .part left with a stale file) are run again, and the summary is the same
cp "$dir/summary.csv" "$tmp/summary.before"
rm -rf "$dir/specimens/s0005"
mv "$dir/specimens/s0009" "$dir/specimens/s0009.part"
echo stale >"$dir/specimens/s0009.part/.curve.csv.part"
touch -d '2000-01-01' "$dir/specimens/s0001/results.csv"
$T series "$tmp/el.plan" --out "$dir" -j 2 --no-plot >/dev/null 2>"$tmp/resume.err"
check "resume exits 0" [ $? -eq 0 ]
check "resume: 10 were finished, 2 run now" grep -q "10 specimens were finished already, 2 run now" "$tmp/resume.err"
check "resume: a finished specimen was not rerun" [ "$(find "$dir/specimens/s0001/results.csv" -newermt '2001-01-01')" = "" ]
check "resume: the stopped run's stale file is gone" [ ! -e "$dir/specimens/s0009/.curve.csv.part" ]
check "resume: the same summary" cmp -s "$tmp/summary.before" "$dir/summary.csv"
# another plan into the same directory is refused
sed 's/replicates = 3/replicates = 2/' "$tmp/el.plan" >"$tmp/other.plan"
$T series "$tmp/other.plan" --out "$dir" >/dev/null 2>"$tmp/other.err"
check "another plan into a series' directory: exit 2, said why" sh -c "[ $? -eq 2 ] && grep -q 'holds another series' '$tmp/other.err'"

# a real interruption: Ctrl-C (SIGINT to the process group) while a DEM
# specimen runs; the elastic ones before it are finished and are kept, the
# stopped one stays .part, the next never starts; the rerun runs those two only
cat >"$tmp/int.plan" <<'PLAN'
replicates = 2
max_time = 60
factor kind = el dem
level kind el = specimen=elastic
level kind dem = specimen=dem
PLAN
if command -v setsid >/dev/null 2>&1; then
    setsid $T series "$tmp/int.plan" --out "$tmp/int" -j 1 --no-plot --quiet 2>"$tmp/int.err" &
    pid=$!
    sleep 1.5
    env kill -s INT -- "-$pid"
    wait $pid
    rc=$?
    check "interrupted series: exit 130 (128 + SIGINT; got $rc)" [ $rc -eq 130 ]
    check "interrupted: the elastic specimens finished, the DEM one stopped in .part" sh -c \
        "[ -d '$tmp/int/specimens/s0001' ] && [ -d '$tmp/int/specimens/s0002' ] && [ -d '$tmp/int/specimens/s0003.part' ] && [ ! -e '$tmp/int/specimens/s0003' ] && [ ! -e '$tmp/int/specimens/s0004.part' ]"
    check "the stopped run was told so (its log)" grep -q "interrupted" "$tmp/int/specimens/s0003.part/run.log"
    $T series "$tmp/int.plan" --out "$tmp/int" -j 2 --no-plot >/dev/null 2>"$tmp/int2.err"
    check "resumed: exit 0" [ $? -eq 0 ]
    check "resumed: 2 finished already, 2 run now" grep -q "2 specimens were finished already, 2 run now" "$tmp/int2.err"
    check "resumed: every specimen finished" [ "$(ls "$tmp/int/specimens" | grep -c '^s000[1-4]$')" -eq 4 ]
else
    echo "skip: no setsid: the interruption is not checked"
fi

# 3. GNU parallel: the emitted job list, run by parallel, collected
if command -v parallel >/dev/null 2>&1; then
    $T series "$tmp/el.plan" --out "$tmp/gp" --emit gnu-parallel >/dev/null
    check "jobs.txt has 12 jobs" [ "$(wc -l <"$tmp/gp/jobs.txt")" -eq 12 ]
    parallel -j 2 <"$tmp/gp/jobs.txt"
    check "GNU parallel ran every job" [ $? -eq 0 ]
    $T series --collect "$tmp/gp" --quiet --no-plot
    check "collect exits 0" [ $? -eq 0 ]
    for f in summary.txt summary.csv anova.csv; do
        check "GNU parallel route: $f byte-identical to -j 2's" cmp "$dir/$f" "$tmp/gp/$f"
    done
else
    echo "skip: GNU parallel not installed (apt-get install parallel)"
fi

# 4. Slurm: the array script's syntax and #SBATCH lines, then each task run
# as Slurm runs it (a dry run of the array: Debian's slurm-wlm is not needed)
$T series "$tmp/el.plan" --out "$tmp/sl" --emit slurm >/dev/null
s=$tmp/sl/series.sbatch
check "series.sbatch: sh -n" sh -n "$s"
command -v bash >/dev/null && check "series.sbatch: bash -n" bash -n "$s"
check "series.sbatch: #!/bin/sh first" [ "$(head -1 "$s")" = "#!/bin/sh" ]
check "series.sbatch: an array of 12 tasks" grep -qx '#SBATCH --array=0-11' "$s"
check "series.sbatch: one task, one CPU each" sh -c "grep -qx '#SBATCH --ntasks=1' '$s' && grep -qx '#SBATCH --cpus-per-task=1' '$s'"
check "series.sbatch: output per task into the series" grep -qx "#SBATCH --output=$tmp/sl/slurm-%A_%a.out" "$s"
check "series.sbatch: every #SBATCH line before the first command" awk '/^#SBATCH/ { if (cmd) exit 1 } !/^#/ && NF { cmd = 1 }' "$s"
i=0
while [ $i -lt 12 ]; do SLURM_ARRAY_TASK_ID=$i sh "$s" || bad "task $i"; i=$((i + 1)); done
$T series --collect "$tmp/sl" --quiet --no-plot
check "Slurm route: summary.csv byte-identical to -j 2's" cmp "$dir/summary.csv" "$tmp/sl/summary.csv"
# a task run twice does nothing the second time
SLURM_ARRAY_TASK_ID=3 sh "$s"
check "a finished task run again exits 0" [ $? -eq 0 ]

# 5. an L9 orthogonal design: the range analysis ranks the factors
cat >"$tmp/l9.plan" <<'PLAN'
specimen = elastic
design = L9
max_time = 60
response = tensile_strength
factor x1 = a b c
factor x2 = a b c
factor x3 = low mid high
level x3 low = specimen_strength_mpa=0.6
level x3 mid = specimen_strength_mpa=0.9
level x3 high = specimen_strength_mpa=1.2
factor x4 = a b c
PLAN
$T series "$tmp/l9.plan" --out "$tmp/l9" -j 2 --quiet --no-plot
check "L9 series exits 0" [ $? -eq 0 ]
check "L9: 9 specimens" [ "$(ls "$tmp/l9/specimens" | wc -l)" -eq 9 ]
r3=$(awk -F, '$2 == "x3" { print $NF }' "$tmp/l9/range.csv")
r1=$(awk -F, '$2 == "x1" { print $NF }' "$tmp/l9/range.csv")
check "L9: R of the strength factor x3 ($r3 MPa) near 0.6, of a dummy ($r1) far smaller" awk -v a="$r3" -v b="$r1" 'BEGIN { exit !(a > 0.5 && a < 0.7 && b < 0.1) }'

# 6. bad plans: refused with the line, nothing written
expect_bad_plan() { # DESCRIPTION PATTERN: the plan in $tmp/bad.plan
    rm -rf "$tmp/never"
    $T series "$tmp/bad.plan" --out "$tmp/never" >/dev/null 2>"$tmp/bad.err"
    rc=$?
    if [ $rc -eq 2 ] && grep -qE "$2" "$tmp/bad.err" && [ ! -e "$tmp/never" ]; then ok "$1 ($(cat "$tmp/bad.err"))"
    else bad "$1: exit $rc, $(cat "$tmp/bad.err")"; fi
}
printf 'replicates = 2\nfrobnicate = 3\n' >"$tmp/bad.plan"; expect_bad_plan "unknown statement" "bad.plan:2: unknown statement 'frobnicate'"
printf 'set no_such_key = 1\n' >"$tmp/bad.plan"; expect_bad_plan "unknown key" "bad.plan:1: .*no_such_key"
printf '\n\nset speed_mm_per_min = -5\n' >"$tmp/bad.plan"; expect_bad_plan "value out of range" "bad.plan:3: speed_mm_per_min"
printf 'factor m = a b\nlevel n a = speed_mm_per_min=5\n' >"$tmp/bad.plan"; expect_bad_plan "a level of no factor" "bad.plan:2: level of 'n'"
printf 'factor m = a b\nlevel m c = speed_mm_per_min=5\n' >"$tmp/bad.plan"; expect_bad_plan "a level the factor lacks" "bad.plan:2: factor m has no level 'c'"
printf 'factor m = a\n' >"$tmp/bad.plan"; expect_bad_plan "one level" "bad.plan:1: factor m needs two levels"
printf 'replicates = 2.5\n' >"$tmp/bad.plan"; expect_bad_plan "fractional replicates" "bad.plan:1: replicates"
printf 'design = L9\nfactor m = a b\n' >"$tmp/bad.plan"; expect_bad_plan "L9 with two levels" "bad.plan:2: design L9 needs 3 levels"
printf 'factor m = a b\nlevel m a = specimen=steel\n' >"$tmp/bad.plan"; expect_bad_plan "an unknown specimen" "bad.plan:2: specimen 'steel'"
printf 'factor m = a b\nfactor m = c d\n' >"$tmp/bad.plan"; expect_bad_plan "a factor twice" "bad.plan:2: factor 'm' is named twice"
printf 'factor m = a;rm b\n' >"$tmp/bad.plan"; expect_bad_plan "a level name a shell would read" "bad.plan:1: level 'a;rm'"

# 7. material files (dem:FILE): bad ones refused with their line
expect_bad_material() { # DESCRIPTION PATTERN
    rm -rf "$tmp/never"
    $T run --specimen "dem:$tmp/bad.material" --out "$tmp/never" --quiet >/dev/null 2>"$tmp/bad.err"
    rc=$?
    if [ $rc -eq 2 ] && grep -qE "$2" "$tmp/bad.err" && [ ! -e "$tmp/never" ]; then ok "$1 ($(cat "$tmp/bad.err"))"
    else bad "$1: exit $rc, $(cat "$tmp/bad.err")"; fi
}
printf 'key,unit\ndem_kn_n_per_m,N/m\n' >"$tmp/bad.material"; expect_bad_material "material: no value column" "bad.material line 1: the header needs a 'key' and a 'value'"
printf 'key,value,unit\ndem_kn_n_per_m,3e4,N/m\nspeed_mm_per_min,5,mm/min\n' >"$tmp/bad.material"; expect_bad_material "material: not a DEM key" "line 3: 'speed_mm_per_min' is not a DEM key"
printf 'key,value,unit\ndem_kn_n_per_m,abc,N/m\n' >"$tmp/bad.material"; expect_bad_material "material: not a number" "line 2: dem_kn_n_per_m: 'abc' is not a number"
printf 'key,value,unit\ndem_kn_n_per_m,3e4,MPa\n' >"$tmp/bad.material"; expect_bad_material "material: a wrong unit" "line 2: dem_kn_n_per_m is in N/m"
printf 'key,value,unit\ndem_kn_n_per_m,3e4,N/m\ndem_kn_n_per_m,4e4,N/m\n' >"$tmp/bad.material"; expect_bad_material "material: a key twice" "line 3: dem_kn_n_per_m is given twice"
printf 'key,value\ndem_kn_n_per_m\n' >"$tmp/bad.material"; expect_bad_material "material: a missing field" "line 2: 1 field"
$T run --specimen dem:nosuch --out "$tmp/never" --quiet >/dev/null 2>"$tmp/bad.err"
check "dem:nosuch: exit 2, names the presets" sh -c "[ $? -eq 2 ] && grep -q 'unknown DEM preset' '$tmp/bad.err'"

[ $fails -eq 0 ] && echo "test_series: all passed" || echo "test_series: $fails failed"
[ $fails -eq 0 ]

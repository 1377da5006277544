#!/usr/bin/env bash
# Output policy, messages and exit codes of cosserat and cosserat-point:
# an earlier run is never mixed with a new one, a refused run writes nothing,
# and each bad input gets one clear line and exit 2.
set -u
exe="$1"
point="$2"
source_dir="$3"
dem="${4:-}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prm="$source_dir/parameters/biaxial.prm"
small=(--set "Biaxial test/Mesh size=2.5" --set "Biaxial test/Axial strain=-0.01"
       --set "Output/Plot=false")
fail() { echo "FAIL: $*"; exit 1; }
# expect STATUS PATTERN LOG: the run's status and a line of its log
expect() {
  [ "$1" -eq "$2" ] || fail "exit $2 instead of $1: $(tail -2 "$4")"
  grep -q -- "$3" "$4" || fail "no '$3' in: $(tail -2 "$4")"
}

# 1. a finished run; a second run into the same folder is refused and changes nothing
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/a" > "$work/a.log" 2>&1 \
  || fail "first run: $(tail -2 "$work/a.log")"
for f in run_info.txt summary.txt used_parameters.prm response.csv solution.pvd; do
  [ -s "$work/a/$f" ] || fail "first run wrote no $f"
done
grep -q "^commit: " "$work/a/run_info.txt" || fail "run_info.txt has no commit"
head -1 "$work/a/used_parameters.prm" | grep -q "^# cosserat .*commit" || fail "used_parameters.prm has no version line"
grep -q "peak of the generalized load" "$work/a/summary.txt" || fail "summary.txt has no peak"
touch "$work/a/stale_from_old_run.vtu"
sum_before=$(cat "$work/a"/* 2>/dev/null | md5sum)
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/a" > "$work/b.log" 2>&1
expect 2 $? "holds the results of an earlier run" "$work/b.log"
[ "$(cat "$work/a"/* 2>/dev/null | md5sum)" = "$sum_before" ] || fail "a refused run changed the earlier results"
# --overwrite empties the folder first: the stale file is gone
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/a" --overwrite > "$work/c.log" 2>&1 \
  || fail "--overwrite: $(tail -2 "$work/c.log")"
[ -e "$work/a/stale_from_old_run.vtu" ] && fail "--overwrite left the earlier run's files"
# a non-empty folder that holds no run is never emptied
mkdir -p "$work/mine" && echo precious > "$work/mine/notes.txt"
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/mine" --overwrite > "$work/d.log" 2>&1
expect 2 $? "holds no earlier run" "$work/d.log"
[ "$(cat "$work/mine/notes.txt")" = precious ] || fail "a foreign folder was touched"
# an output directory that cannot be created: exit 2, one line naming the entry
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/mine/notes.txt/sub" > "$work/e.log" 2>&1
expect 2 $? "Output/Directory" "$work/e.log"
[ "$(wc -l < "$work/e.log")" -le 3 ] || fail "the directory error is not short: $(cat "$work/e.log")"
grep -q "Total wallclock" "$work/e.log" && fail "a timer table after a directory error"
echo "output policy: refusal keeps the earlier run, --overwrite replaces it, a foreign folder is never emptied"

# 2. refused runs write nothing
refuse() { # pattern, then arguments
  local pattern="$1"; shift
  rm -rf "$work/x"
  "$exe" "$@" --set "Output/Directory=$work/x" > "$work/r.log" 2>&1
  local status=$?
  [ "$status" -eq 2 ] || fail "exit $status for '$*' (expected 2): $(tail -2 "$work/r.log")"
  grep -q -- "$pattern" "$work/r.log" || fail "no '$pattern' for '$*': $(tail -2 "$work/r.log")"
  [ -e "$work/x" ] && fail "a refused run ('$*') created its output directory"
  return 0
}
refuse "(--set \"Biaxial test/Axial strain=0.05\")" "$prm" --set "Biaxial test/Axial strain=0.05"
refuse "there is no subsection 'Biaxal test'" "$prm" --set "Biaxal test/Mesh size=1"
refuse "gives 'Biaxial test/Mesh size' twice" "$prm" --set "Biaxial test/Mesh size=1" --set "Biaxial test/Mesh size=2"
refuse "option --overwrite is given twice" "$prm" --overwrite --overwrite
refuse "unknown option '--frobnicate'" "$prm" --frobnicate
refuse "does not match" "$prm" --set "Linear solver/Direct solver=Amesos_Superludist"
printf 'set Problem = biaxial\nsubsection Output\n  set Plot = true\n  set Plot = false\nend\n' > "$work/dup.prm"
refuse "line 4: entry 'Output/Plot' is set again (first on line 3)" "$work/dup.prm"
printf 'set Problem = biaxial\n\x00\x01\xfe\xff\n' > "$work/binary.prm"
refuse "line 2 holds the byte 0x00" "$work/binary.prm"
LC_ALL=C grep -q $'\x01' "$work/r.log" && fail "the binary file's bytes were echoed"
# 3. jobs that cannot fit: refused at once, without allocating
start=$(date +%s)
refuse "set by 'Biaxial test/Mesh size'" "$prm" --set "Biaxial test/Mesh size=1e-3"
grep -q -- "--force" "$work/r.log" || fail "the memory refusal does not mention --force"
[ $(( $(date +%s) - start )) -le 10 ] || fail "the memory refusal took more than 10 s"
echo "refusals (exit 2, nothing written): --set origin, subsection, repeated --set/option, unknown option, absent solver, duplicate entry, binary file, memory"

# 4. warnings for legal but doubtful input
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/w" \
  --set "Material normal/Micropolar hypoplastic/Dilatancy angle=40" > "$work/w.log" 2>&1
grep -q "warning: .*Dilatancy angle' = 40 exceeds the friction angle" "$work/w.log" \
  || fail "no warning for psi > phi: $(grep -i warn "$work/w.log" | head -3)"
echo "warning for psi > phi"

# 5. exit 3 gives its reason on stderr; --quiet keeps progress and summary
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/s" --set "Step control/Maximum cutbacks=0" \
  --set "Newton/Maximum iterations=1" > "$work/s.out" 2> "$work/s.err"
status=$?
[ "$status" -eq 3 ] || fail "a run that cannot converge gave exit $status, not 3"
grep -q "no convergence" "$work/s.err" || fail "the stop reason is not on stderr"
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/q" --quiet > "$work/q.out" 2>&1 \
  || fail "--quiet run failed"
grep -q "  step    1 " "$work/q.out" || fail "--quiet dropped the progress lines"
grep -q "peak of the generalized load" "$work/q.out" || fail "--quiet dropped the summary"
grep -q -e "Total wallclock" -e "iteration 1" "$work/q.out" && fail "--quiet kept the timer table or Newton's log"
echo "exit 3 on stderr; --quiet"

# 6. placeholders in the output directory
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/l{Material normal/Internal length}_h{Biaxial test/Mesh size}" \
  > "$work/p.log" 2>&1 || fail "placeholder run: $(tail -2 "$work/p.log")"
[ -s "$work/l1.0_h2.5/response.csv" ] || fail "no folder $work/l1.0_h2.5: $(ls "$work")"
"$exe" "$prm" --set "Output/Directory=$work/l{Material normal/Nonsense}" > "$work/p2.log" 2>&1
expect 2 $? "placeholder {Material normal/Nonsense} does not name an entry" "$work/p2.log"
ls "$work" | grep -q "^l{" && fail "a refused placeholder created a folder"
echo "placeholders"

# 7. cosserat-point: the same policy
pprm="$source_dir/parameters/triaxial_compression.prm"
"$point" run "$pprm" --set "Output/Directory=$work/pt" --set "Output/Plot=false" > "$work/pt.log" 2>&1 \
  || fail "cosserat-point run: $(tail -2 "$work/pt.log")"
for f in run_info.txt summary.txt used_parameters.prm response.csv; do
  [ -s "$work/pt/$f" ] || fail "cosserat-point wrote no $f"
done
"$point" run "$pprm" --set "Output/Directory=$work/pt" > "$work/pt2.log" 2>&1
expect 2 $? "holds the results of an earlier run" "$work/pt2.log"
"$point" run "$pprm" --set "Output/Directory=$work/pt" --set "Output/Plot=false" --overwrite --quiet \
  > "$work/pt3.log" 2>&1 || fail "cosserat-point --overwrite: $(tail -2 "$work/pt3.log")"
grep -q "stage(s)" "$work/pt3.log" && fail "cosserat-point --quiet kept the header"
grep -q "results in" "$work/pt3.log" || fail "cosserat-point --quiet dropped the summary"
echo "cosserat-point: refusal, --overwrite, --quiet"

# 8. the command-line dialect is the same in all three programs
for program in "$exe" "$point run" ${dem:+"$dem"}; do
  case "$program" in *point*) file="$pprm" ;; *dem*) file="$source_dir/parameters/dem_biaxial.prm" ;; *) file="$prm" ;; esac
  $program "$file" --quiet --quiet --set "Output/Directory=$work/y" > "$work/y.log" 2>&1
  expect 2 $? "given twice" "$work/y.log"
  $program "$file" --set "Output/Directory=$work/y" --set "Output/Directory=$work/y2" > "$work/y.log" 2>&1
  expect 2 $? "gives 'Output/Directory' twice" "$work/y.log"
  $program "$work/dup.prm" --set "Output/Directory=$work/y" > "$work/y.log" 2>&1
  expect 2 $? "is set again" "$work/y.log"
  [ -e "$work/y" ] && fail "$program created its directory for refused input"
done
for program in "$exe" "$point" ${dem:+"$dem"}; do
  "$program" --version > "$work/v.log" 2>&1 || fail "$program --version failed"
  grep -q "commit" "$work/v.log" || fail "$program --version has no commit"
done
echo "same dialect: repeated options and --set refused, duplicate entries refused, --version in ${dem:+three}${dem:-two} programs"
echo PASS

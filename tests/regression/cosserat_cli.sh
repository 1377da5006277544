#!/usr/bin/env bash
# Command-line behaviour of cosserat: a small biaxial run writes every
# output; bad input stops before any computation with a message naming the
# entry and the file, and leaves an existing output directory untouched.
set -u
exe="$1"
source_dir="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect_error() { # NAME PATTERN -- command...
  local name="$1" pattern="$2"
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  [ "$rc" -ne 0 ] || { fail "$name: exit status 0"; return; }
  grep -q -- "$pattern" <<<"$out" || fail "$name: message lacks '$pattern': $out"
  if grep -qiE 'terminate called|stacktrace|core dumped|An error occurred in line|MPI_ABORT' <<<"$out"; then
    fail "$name: crash-like output: $out"
  fi
}

prm="$source_dir/parameters/biaxial.prm"
small=(--set "Biaxial test/Mesh size=2.5" --set "Biaxial test/Axial strain=-0.01"
       --set "Linear solver/Direct solver=Amesos_Klu" --set "Linear solver/Type=direct")
"$exe" "$prm" "${small[@]}" --set "Output/Directory=$work/out" > "$work/log" 2>&1 \
  || fail "small run: $(tail -5 "$work/log")"
for f in solution.pvd response.csv steps.csv used_parameters.prm solution_00000.pvtu; do
  [ -s "$work/out/$f" ] || fail "missing $f"
done
ls "$work/out"/solution_00000.0.vtu > /dev/null 2>&1 || ls "$work/out"/solution_00000*.vtu > /dev/null 2>&1 || fail "no vtu"
if command -v gnuplot > /dev/null; then [ -s "$work/out/response.png" ] || fail "no response.png"; fi
head -1 "$work/out/response.csv" | grep -q '^step,eps_axial,sigma_1,sigma_3,eps_vol,force_top' || fail "response header"
head -1 "$work/out/steps.csv" | grep -q 'newton_iterations' || fail "steps header"
grep -q "remaining" "$work/log" || fail "no progress line"
grep -q "DisplacementDisplacement\|displacement" "$work/out"/solution_00000*.vtu || fail "no displacement field"
for field in omega T12 T21 M31 M32 void_ratio accumulated_deviatoric_strain continuum_rotation relative_rotation mpi_rank; do
  grep -q "Name=\"$field\"" "$work/out"/solution_00000*.vtu || fail "no field $field"
done
# the final axial strain and a compressive sigma_1 above the confining pressure
tail -1 "$work/out/response.csv" | awk -F, '{ exit(($2 < -0.00999 && $3 < -150) ? 0 : 1) }' \
  || fail "final response: $(tail -1 "$work/out/response.csv")"

mkdir -p "$work/keep" && echo precious > "$work/keep/response.csv"
keep=(--set "Output/Directory=$work/keep")
expect_error "l = 0" "Material normal/Internal length" -- "$exe" "$prm" "${keep[@]}" --set "Material normal/Internal length=0"
expect_error "h = 0" "Biaxial test/Mesh size" -- "$exe" "$prm" "${keep[@]}" --set "Biaxial test/Mesh size=0"
expect_error "h < 0" "Biaxial test/Mesh size" -- "$exe" "$prm" "${keep[@]}" --set "Biaxial test/Mesh size=-1"
expect_error "strain sign" "Biaxial test/Axial strain" -- "$exe" "$prm" "${keep[@]}" --set "Biaxial test/Axial strain=0.05"
expect_error "unknown entry" "Mesh sise" -- "$exe" "$prm" "${keep[@]}" --set "Biaxial test/Mesh sise=1"
expect_error "malformed" "Mesh size" -- "$exe" "$prm" "${keep[@]}" --set "Biaxial test/Mesh size=abc"
expect_error "missing file" "no_such.prm" -- "$exe" "$work/no_such.prm"
sed 's/set Friction angle        = 35/set Friction angle = 95/' "$prm" > "$work/bad.prm"
expect_error "friction angle in file" "bad.prm" -- "$exe" "$work/bad.prm" "${keep[@]}"
sed 's/set Platens            = smooth/set Platens = sticky/' "$prm" > "$work/bad2.prm"
expect_error "selection" "sticky" -- "$exe" "$work/bad2.prm" "${keep[@]}"
[ "$(cat "$work/keep/response.csv")" = precious ] || fail "output directory was touched"
[ "$(ls "$work/keep")" = response.csv ] || fail "files written into the output directory"
: > "$work/empty.prm"
expect_error "empty file" "is empty" -- "$exe" "$work/empty.prm"
mkdir -p "$work/dir.prm"
expect_error "directory" "is a directory" -- "$exe" "$work/dir.prm"
grep -q "^cosserat [0-9.]* (commit " <<<"$("$exe" --version)" || fail "--version: $("$exe" --version 2>&1)"
grep -q "subsection" <<<"$("$exe" --parameters)" || fail "--parameters lists no parameters"

if [ "$failures" -eq 0 ]; then echo "cosserat CLI: all checks passed"; exit 0; fi
echo "cosserat CLI: $failures check(s) failed"; exit 1

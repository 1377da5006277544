#!/usr/bin/env bash
# Command-line behaviour of cosserat-point: the calibration output, the
# default triaxial run, and clear errors (non-zero exit, message naming the
# argument or entry, nothing overwritten) on bad input.
set -u
exe="$1"
source_dir="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_error NAME PATTERN -- command...
expect_error() {
  local name="$1" pattern="$2"
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -eq 0 ]; then fail "$name: exit status 0"; return; fi
  if ! grep -q -- "$pattern" <<<"$out"; then fail "$name: message lacks '$pattern': $out"; fi
  if grep -qiE 'abort|terminate called|stacktrace|core dumped|An error occurred in line' <<<"$out"; then
    fail "$name: crash-like output: $out"
  fi
}

# calibration
out=$("$exe" calibrate --E 200 --phi 35 --psi 10 --nu 0.2 --csv)
[ "$(sed -n 1p <<<"$out")" = "C1,C2,C3,C4" ] || fail "csv header: $out"
awk -F, 'NR==2 { ok = ($1 > -55.566 && $1 < -55.555 && $2 > -142.553 && $2 < -142.552 &&
                      $3 > -523.674 && $3 < -523.672 && $4 > -151.009 && $4 < -151.008);
                 exit(ok ? 0 : 1) }' <<<"$out" || fail "csv values: $out"
digits=$(sed -n 2p <<<"$out" | cut -d, -f3 | tr -d -- '-.' | sed 's/^0*//')
[ ${#digits} -ge 6 ] || fail "fewer than 6 significant digits: $out"
expect_error "phi out of range" "\-\-phi" -- "$exe" calibrate --E 200 --phi 95 --psi 10 --nu 0.2
expect_error "phi zero" "\-\-phi" -- "$exe" calibrate --E 200 --phi 0 --psi 10 --nu 0.2
expect_error "nu 0.5" "\-\-nu" -- "$exe" calibrate --E 200 --phi 35 --psi 10 --nu 0.5
expect_error "not a number" "\-\-E" -- "$exe" calibrate --E abc --phi 35 --psi 10 --nu 0.2
expect_error "missing" "\-\-psi" -- "$exe" calibrate --E 200 --phi 35 --nu 0.2
expect_error "unknown arg" "\-\-foo" -- "$exe" calibrate --foo 1

# biaxial (plane-strain) calibration: C1 = -E/(3(1 + nu)) from the start
# conditions alone; the other constants are checked by feeding them back to
# 'check', whose plane-strain path must become stationary at phi = 35 deg
out=$("$exe" calibrate --test biaxial --E 200 --phi 35 --psi 10 --nu 0.2 --csv 2> "$work/csv_err")
[ "$(sed -n 1p <<<"$out")" = "C1,C2,C3,C4" ] || fail "biaxial csv header: $out"
[ "$(wc -l <<<"$out")" -eq 2 ] || fail "biaxial csv is not header + one line: $out"
awk -F, 'NR==2 { exit(($1 > -55.55556 && $1 < -55.55555) ? 0 : 1) }' <<<"$out" || fail "biaxial C1: $out"
digits=$(sed -n 2p <<<"$out" | cut -d, -f2 | tr -d -- '-.' | sed 's/^0*//')
[ ${#digits} -ge 6 ] || fail "biaxial: fewer than 6 significant digits: $out"
grep -q "sigma33/sigma2 at failure" "$work/csv_err" || fail "biaxial csv: no out-of-plane ratio: $(cat "$work/csv_err")"
IFS=, read -r c1 c2 c3 c4 <<<"$(sed -n 2p <<<"$out")"
chk=$("$exe" check --C1 "$c1" --C2 "$c2" --C3 "$c3" --C4 "$c4") || fail "check of the biaxial constants failed"
grep -q "PS phi = 35.0 deg (ratio 3.69)" <<<"$chk" || fail "biaxial constants not stationary at phi = 35 in plane strain: $chk"
txt=$("$exe" calibrate --test biaxial --E 200 --phi 35 --psi 10 --nu 0.2)
grep -q "sigma33/sigma2 at failure (out of plane) = [0-9]" <<<"$txt" || fail "biaxial text: no out-of-plane ratio"
grep -q "Admissibility of C1..C4" <<<"$txt" || fail "biaxial text: no admissibility report"
# triaxial default: unchanged csv, and the report tells that plane strain mobilises far more
[ "$("$exe" calibrate --test triaxial --E 200 --phi 35 --psi 10 --nu 0.2 --csv)" = \
  "$("$exe" calibrate --E 200 --phi 35 --psi 10 --nu 0.2 --csv)" ] || fail "--test triaxial differs from the default"
txt=$("$exe" calibrate --E 200 --phi 35 --psi 10 --nu 0.2)
grep -q "sigma1/sigma2 = 11.47" <<<"$txt" || fail "triaxial report: plane-strain ratio 11.47 missing: $txt"
grep -q "WARNING: plane strain mobilises" <<<"$txt" || fail "triaxial report: no warning"
# check: the degenerate set has no plane-strain stationary state
chk=$("$exe" check --C1 -75.4 --C2 -190.8 --C3 -819.5 --C4 -182.9)
grep -q "PS no stationary state up to 50 %" <<<"$chk" || fail "check: degenerate set: $chk"
expect_error "test name" "\-\-test" -- "$exe" calibrate --test shear --E 200 --phi 35 --psi 10 --nu 0.2
expect_error "test value missing" "\-\-test" -- "$exe" calibrate --E 200 --phi 35 --psi 10 --nu 0.2 --test
expect_error "biaxial nu 1" "\-\-nu" -- "$exe" calibrate --test biaxial --E 200 --phi 35 --psi 10 --nu 1
expect_error "biaxial psi" "\-\-psi" -- "$exe" calibrate --test biaxial --E 200 --phi 35 --psi 90 --nu 0.2
expect_error "biaxial no solution" "no admissible solution" -- "$exe" calibrate --test biaxial --E 20 --phi 65 --psi 10 --nu 0.2 --csv
out=$("$exe" calibrate --test biaxial --E 20 --phi 65 --psi 10 --nu 0.2 --csv 2>/dev/null)
[ -z "$out" ] || fail "no-solution calibration wrote to stdout: $out"
expect_error "check missing" "\-\-C4" -- "$exe" check --C1 -55 --C2 -142 --C3 -523
expect_error "check not a number" "\-\-C2" -- "$exe" check --C1 -55 --C2 x --C3 -523 --C4 -151
expect_error "check C1 sign" "\-\-C1" -- "$exe" check --C1 55 --C2 -142 --C3 -523 --C4 -151
expect_error "check unknown" "\-\-C5" -- "$exe" check --C5 1

# a material section given as biaxial quantities: the plane-strain element
# test reaches sigma1/sigma2 = R_f(35 deg) = 3.6902
cp "$source_dir/parameters/biaxial_loading_unloading.prm" "$work/biax.prm"
"$exe" run "$work/biax.prm" --set "Output/Directory=$work/biax" \
  --set "Material/Micropolar hypoplastic/Constants given as=biaxial quantities" \
  --set "Strain path/Targets=-0.25" --set "Strain path/Maximum increment=1e-3" \
  > "$work/biax_log" 2>&1 || fail "biaxial-quantities run: $(cat "$work/biax_log")"
grep -q "sigma_1/sigma_3 = 3.690" "$work/biax_log" || fail "biaxial-quantities run: $(tail -3 "$work/biax_log")"
expect_error "biaxial section no solution" "biaxial quantities" -- "$exe" run "$work/biax.prm" \
  --set "Output/Directory=$work/biax2" \
  --set "Material/Micropolar hypoplastic/Constants given as=biaxial quantities" \
  --set "Material/Micropolar hypoplastic/Stiffness ratio=20" \
  --set "Material/Micropolar hypoplastic/Friction angle=65"
[ ! -e "$work/biax2" ] || fail "biaxial section without solution wrote output"

# the default run, into a scratch directory
cp "$source_dir/parameters/triaxial_compression.prm" "$work/run.prm"
"$exe" run "$work/run.prm" --set "Output/Directory=$work/out" > "$work/log" 2>&1 || fail "default run: $(cat "$work/log")"
[ -s "$work/out/response.csv" ] || fail "no response.csv"
[ -s "$work/out/used_parameters.prm" ] || fail "no used_parameters.prm"
if command -v gnuplot > /dev/null; then [ -s "$work/out/response.png" ] || fail "no response.png"; fi
head -1 "$work/out/response.csv" | grep -q "eps_axial,eps_vol,sigma_1,sigma_3,p,q,stress_ratio" || fail "csv header"
# at 20 % axial strain: sigma_1/sigma_3 = R_f(35 deg) = 3.6902, slope of eps_v = -tan(10 deg)
tail -1 "$work/out/response.csv" | awk -F, '{ exit(($18 < -0.19999 && $24 > 3.689 && $24 < 3.691) ? 0 : 1) }' \
  || fail "final state: $(tail -1 "$work/out/response.csv")"
grep -q "100%" "$work/log" || fail "no progress lines"

# bad input: nothing written, message names the entry and the file
mkdir -p "$work/keep" && echo precious > "$work/keep/response.csv"
bad() { # NAME PATTERN SED-EXPRESSION
  sed "$3" "$work/run.prm" > "$work/bad.prm"
  expect_error "$1" "$2" -- "$exe" run "$work/bad.prm" --set "Output/Directory=$work/keep"
  [ "$(cat "$work/keep/response.csv")" = precious ] || fail "$1: output overwritten"
}
bad "l <= 0" "Internal length" 's/set Internal length = 1.0/set Internal length = 0/'
bad "unknown law" "micropolar hypoplastik" 's/set Law             = micropolar hypoplastic/set Law = micropolar hypoplastik/'
bad "wrong sign target" "Targets" 's/set Targets *= -0.2/set Targets = 0.2/'
bad "negative cell pressure" "Confining pressure" 's/set Confining pressure = 100/set Confining pressure = -100/'
bad "old name of the cell pressure" "write 'Strain path/Confining pressure'" 's/set Confining pressure = 100/set Confining stress = -100/'
bad "old name of the subsection" "write 'Strain path'" 's/subsection Strain path/subsection Element test/'
bad "unknown entry" "Maximum incremnt" 's/set Maximum increment *= 1e-4/set Maximum incremnt = 1e-4/'
bad "malformed number" "bad.prm" 's/set Friction angle        = 35/set Friction angle = 3x5/'
bad "friction angle" "friction angle" 's/set Friction angle        = 35/set Friction angle = 120/'
grep -q "bad.prm" <<<"$("$exe" run "$work/bad.prm" 2>&1)" || fail "file not named"
expect_error "missing file" "no_such.prm" -- "$exe" run "$work/no_such.prm"
expect_error "bad override" "Internal lenght" -- "$exe" run "$work/run.prm" --set "Material/Internal lenght=1"
[ "$(cat "$work/keep/response.csv")" = precious ] || fail "output overwritten"
: > "$work/empty.prm"
expect_error "empty file" "is empty" -- "$exe" run "$work/empty.prm"
mkdir -p "$work/dir.prm"
expect_error "directory" "is a directory" -- "$exe" run "$work/dir.prm"
grep -q "^cosserat-point [0-9.]* (commit " <<<"$("$exe" --version)" || fail "--version: $("$exe" --version 2>&1)"
grep -q "subsection" <<<"$("$exe" --parameters)" || fail "--parameters lists no parameters"

# repeated arguments, extra arguments and doubtful input
expect_error "--E twice" "\-\-E is given twice" -- "$exe" calibrate --E 200 --phi 35 --psi 10 --nu 0.2 --E 300
expect_error "--C1 twice" "\-\-C1 is given twice" -- "$exe" check --C1 -55 --C1 -56 --C2 -142 --C3 -523 --C4 -151
expect_error "--parameters with an argument" "takes no other argument" -- "$exe" --parameters --set "Material/Law=x"
"$exe" calibrate --E 200 --phi 30 --psi 35 --nu 0.2 > "$work/psi.out" 2> "$work/psi.err" || fail "calibrate with psi > phi failed"
grep -q "cosserat-point: warning: --psi 35 exceeds the friction angle --phi 30" "$work/psi.err" \
  || fail "calibrate gives no warning for psi > phi: $(cat "$work/psi.err")"
"$exe" run "$work/run.prm" --set "Output/Directory=$work/strain99" --set "Strain path/Targets=-0.99" \
  --set "Strain path/Maximum increment=1e-3" --set "Output/Plot=false" > "$work/s99.out" 2> "$work/s99.err"
grep -q "warning: 'Strain path/Targets' = -0.99 drives the material point to 99 % axial strain" "$work/s99.err" \
  || fail "no warning for 99 % strain: $(cat "$work/s99.err")"

# SIGINT: stop after the current increment, keep the rows done, exit 130
"$exe" run "$work/run.prm" --set "Output/Directory=$work/int" --set "Strain path/Maximum increment=2e-7" \
  --set "Output/Plot=false" > "$work/int.out" 2> "$work/int.err" &
pid=$!
for _ in $(seq 1 200); do grep -q "increment" "$work/int.out" 2> /dev/null && break; sleep 0.05; done
kill -INT $pid
wait $pid
rc=$?
[ "$rc" -eq 130 ] || fail "SIGINT: exit $rc, not 130: $(cat "$work/int.err")"
grep -q "interrupted by SIGINT" "$work/int.err" || fail "SIGINT: no message: $(cat "$work/int.err")"
rows=$(($(wc -l < "$work/int/response.csv") - 1))
[ "$rows" -gt 1 ] && [ "$rows" -lt 1000001 ] || fail "SIGINT: response.csv has $rows rows"
grep -q "interrupted" "$work/int/summary.txt" || fail "SIGINT: summary.txt does not say so"
grep -q -- "--restart" "$work/int.err" && fail "SIGINT: suggests --restart, which cosserat-point has not"

if [ "$failures" -eq 0 ]; then echo "cosserat-point CLI: all checks passed"; exit 0; fi
echo "cosserat-point CLI: $failures check(s) failed"; exit 1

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
bad "wrong sign target" "Targets" 's/set Targets           = -0.2/set Targets = 0.2/'
bad "positive cell pressure" "Confining stress" 's/set Confining stress  = -100/set Confining stress = 100/'
bad "unknown entry" "Maximum incremnt" 's/set Maximum increment = 1e-4/set Maximum incremnt = 1e-4/'
bad "malformed number" "bad.prm" 's/set Friction angle        = 35/set Friction angle = 3x5/'
bad "friction angle" "friction angle" 's/set Friction angle        = 35/set Friction angle = 120/'
grep -q "bad.prm" <<<"$("$exe" run "$work/bad.prm" 2>&1)" || fail "file not named"
expect_error "missing file" "no_such.prm" -- "$exe" run "$work/no_such.prm"
expect_error "bad override" "Internal lenght" -- "$exe" run "$work/run.prm" --set "Material/Internal lenght=1"
[ "$(cat "$work/keep/response.csv")" = precious ] || fail "output overwritten"

if [ "$failures" -eq 0 ]; then echo "cosserat-point CLI: all checks passed"; exit 0; fi
echo "cosserat-point CLI: $failures check(s) failed"; exit 1

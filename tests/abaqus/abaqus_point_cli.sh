#!/usr/bin/env bash
# `cosserat-point run` with the Abaqus UMAT host: the von Mises Fortran UMAT
# in triaxial compression ends on the closed form, with its named state
# variables as CSV columns; a library given relative to the parameter file
# is found there; a UMAT that writes NaN stops the run with exit 3 naming
# element 1, point 1; a missing library is refused with exit 2 naming the
# entry. Usage: abaqus_point_cli.sh COSSERAT_POINT SOURCE_DIR TEST_UMATS_LIBRARY
set -u
exe="$1"
source_dir="$2"
umats="$3"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
prm="$source_dir/tests/abaqus/triaxial_von_mises.prm"

"$exe" run "$prm" --set "Material/Abaqus umat/Library=$umats" \
  --set "Output/Directory=$work/vm" --quiet > "$work/vm.log" 2>&1 || fail "von Mises: $(cat "$work/vm.log")"
head -1 "$work/vm/response.csv" | grep -q ',eqps,ep11,ep22,ep33,ep12,umat_strain_11,' \
  || fail "no named STATEV columns: $(head -1 "$work/vm/response.csv")"
# the last row: sigma1 - sigma3 = sigma_y0 + E H/(E + H) (0.01 - sigma_y0/E), eqps = that/H
awk -F, -v E=20000 -v sy=60 -v H=2000 '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { t11 = $col["T11"]; ep = $col["eqps"]; e = -$col["eps11"] }
  END { q = sy + E * H / (E + H) * (e - sy / E); d = (-100 - q) - t11; if (d < 0) d = -d
        p = ep - (q - sy) / H; if (p < 0) p = -p
        if (e < 0.0099 || d > 1e-8 * q || p > 1e-12) { print "T11 " t11 " vs " -100 - q ", eqps " ep; exit 1 } }' \
  "$work/vm/response.csv" || fail "the von Mises run does not end on the closed form"
echo "von Mises UMAT: closed form at eps11 = -1 %, STATEV columns named"

# relative to the parameter file's folder
mkdir -p "$work/here"
cp "$umats" "$work/here/libmine.so"
sed 's/set Material name /set Library = libmine.so\n    set Material name /' "$prm" > "$work/here/input.prm"
(cd / && "$exe" run "$work/here/input.prm" --set "Output/Directory=$work/rel" --quiet > "$work/rel.log" 2>&1) \
  || fail "library relative to the parameter file: $(cat "$work/rel.log")"
echo "a library named relative to the parameter file is found there"

"$exe" run "$prm" --set "Material/Abaqus umat/Library=$umats" --set "Material/Abaqus umat/Material name=NAN" \
  --set "Material/Abaqus umat/Properties=20000, 0.3, 0, 0" --set "Material/Abaqus umat/Number of state variables=0" \
  --set "Material/Abaqus umat/State variable names=" \
  --set "Output/Directory=$work/nan" --quiet > "$work/nan.log" 2>&1
status=$?
[ $status -eq 3 ] || fail "NaN: exit $status, not 3: $(cat "$work/nan.log")"
grep -q "element 1, point 1: the UMAT returned a non-finite" "$work/nan.log" \
  || fail "NaN: element and point not named: $(cat "$work/nan.log")"
echo "NaN: exit 3 naming element 1, point 1"

"$exe" run "$prm" --set "Material/Abaqus umat/Library=$work/missing.so" \
  --set "Output/Directory=$work/bad" > "$work/bad.log" 2>&1
status=$?
[ $status -eq 2 ] && grep -q "Material/Abaqus umat/Library" "$work/bad.log" \
  || fail "missing library: exit $status: $(cat "$work/bad.log")"
[ ! -e "$work/bad" ] || fail "output written for bad input"
echo "missing library: exit 2 naming the entry, nothing written"
echo PASS

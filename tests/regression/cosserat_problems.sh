#!/usr/bin/env bash
# The shipped inputs of periodic shear, simple shear and the loose-layer
# biaxial specimen run (on coarse meshes) and write their outputs; the
# profile of periodic shear is the same on 1 and 2 MPI ranks; a bad
# void-ratio file stops the run before any output with exit 2.
set -u
exe="$1"
source_dir="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
klu=(--set "Linear solver/Type=direct" --set "Linear solver/Direct solver=Amesos_Klu")

# periodic shear
ps=(--set "Periodic shear/Height=5" --set "Periodic shear/Mesh size=0.25"
    --set "Periodic shear/Shear strain=0.05" --set "Material/Internal length=0.5")
"$exe" "$source_dir/parameters/periodic_shear.prm" "${ps[@]}" "${klu[@]}" \
  --set "Output/Directory=$work/ps1" > "$work/ps1.log" 2>&1 || fail "periodic shear: $(tail -3 "$work/ps1.log")"
head -1 "$work/ps1/response.csv" | grep -q '^step,shear_strain,shear_stress,normal_stress,vertical_strain' \
  || fail "periodic shear response header: $(head -1 "$work/ps1/response.csv")"
[ "$(head -1 "$work/ps1/profile.csv")" = "y,u1,u2,omega" ] || fail "profile header"
[ -s "$work/ps1/profile_00000.csv" ] || fail "no profile_00000.csv"
[ "$(($(wc -l < "$work/ps1/profile.csv") - 1))" -eq 21 ] || fail "profile rows: $(wc -l < "$work/ps1/profile.csv")"
awk -F, 'NR > 2 && $1 <= prev { bad = 1 } NR > 1 { prev = $1 } END { exit bad }' "$work/ps1/profile.csv" \
  || fail "profile not ordered by y"
# the top moved by U = 0.05 * 5 mm, omega = 0 at both walls
awk -F, 'NR == 2 && ($2 != 0 || $4 != 0) { exit 1 } END { if ($2 < 0.2499999 || $2 > 0.2500001 || $4 != 0) exit 1 }' \
  "$work/ps1/profile.csv" || fail "profile end values: $(sed -n '2p;$p' "$work/ps1/profile.csv")"
tail -1 "$work/ps1/response.csv" | awk -F, '{ if ($4 > -99.9999 || $4 < -100.0001 || $3 <= 0) exit 1 }' \
  || fail "normal or shear stress: $(tail -1 "$work/ps1/response.csv")"
if command -v mpirun > /dev/null; then
  mpirun -np 2 "$exe" "$source_dir/parameters/periodic_shear.prm" "${ps[@]}" "${klu[@]}" \
    --set "Output/Directory=$work/ps2" > "$work/ps2.log" 2>&1 || fail "periodic shear, 2 ranks: $(tail -3 "$work/ps2.log")"
  paste -d, "$work/ps1/profile.csv" "$work/ps2/profile.csv" | awk -F, 'NR > 1 {
      for (i = 1; i <= 4; ++i) { d = $i - $(i + 4); if (d < 0) d = -d; if (d > 1e-8) bad = 1 } }
      END { exit bad }' || fail "profile differs between 1 and 2 ranks"
fi

# simple shear under a rigid plate
"$exe" "$source_dir/parameters/simple_shear_rigid_plate.prm" --set "Simple shear/Mesh size=5" \
  --set "Simple shear/Shear strain=0.01" "${klu[@]}" --set "Output/Directory=$work/ss" > "$work/ss.log" 2>&1 \
  || fail "simple shear: $(tail -3 "$work/ss.log")"
head -1 "$work/ss/response.csv" | grep -q '^step,shear_strain,shear_force,shear_stress,normal_stress,vertical_strain' \
  || fail "simple shear response header"
awk -F, 'NR > 1 { if ($5 > -99.9999 || $5 < -100.0001) bad = 1 } END { exit bad }' "$work/ss/response.csv" \
  || fail "simple shear normal stress not -100"
tail -1 "$work/ss/response.csv" | awk -F, '{ if ($3 <= 0 || ($4 - $3 / 80) > 1e-9 || ($3 / 80 - $4) > 1e-9) exit 1 }' \
  || fail "shear force and stress: $(tail -1 "$work/ss/response.csv")"

# the loose-layer specimen parses and takes one step
"$exe" "$source_dir/parameters/biaxial_loose_layer.prm" --set "Step control/Maximum steps=1" "${klu[@]}" \
  --set "Output/Directory=$work/ll" > "$work/ll.log" 2>&1 || fail "loose layer: $(tail -3 "$work/ll.log")"
[ -s "$work/ll/response.csv" ] || fail "loose layer: no response.csv"

# a bad void-ratio file: exit 2, the entry named, no output directory
printf 'x,y,e\n0,0,0.6\n25,0,0.6\n0,100,0.6\n25,100,0.99\n' > "$work/loose.csv"
for case in "missing:$work/none.csv:does not exist" "range:$work/loose.csv:line 5"; do
  IFS=: read -r name file pattern <<<"$case"
  out=$("$exe" "$source_dir/parameters/biaxial.prm" --set "Void ratio field/Type=file" \
        --set "Void ratio field/File=$file" \
        --set "Material normal/Law=micropolar hypoplastic void ratio" \
        --set "Material soft/Law=micropolar hypoplastic void ratio" \
        --set "Output/Directory=$work/bad_$name" 2>&1)
  rc=$?
  [ "$rc" -eq 2 ] || fail "bad void-ratio file ($name): exit $rc"
  grep -q -- "$pattern" <<<"$out" || fail "bad void-ratio file ($name): message lacks '$pattern': $out"
  grep -q "Void ratio field\|$file" <<<"$out" || fail "bad void-ratio file ($name): no entry or file named: $out"
  [ ! -e "$work/bad_$name" ] || fail "bad void-ratio file ($name): output directory created"
done

[ "$failures" -eq 0 ] && echo "cosserat_problems: all checks passed"
exit $((failures > 0))

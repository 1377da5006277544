#!/usr/bin/env bash
# `cosserat` with the Abaqus interface, on small meshes (a few seconds each):
#  1. an elastic Fortran UMAT through the host, with G = mu and mu_c = mu/2,
#     is law (c): a periodic shear with fixed rotations (boundary layers, the
#     couple stresses at work) gives the native response and profile to
#     1e-10, on 1 and 2 ranks;
#  2. the von Mises Fortran UMAT (13 STATEV, named) in homogeneous simple
#     shear follows the closed form tau(gamma) of J2 with linear hardening
#     on 1 and 2 ranks; its state variables are VTU cell fields; a run
#     interrupted by SIGINT and restarted from its checkpoint (STATEV
#     included) ends as the uninterrupted one;
#  3. the project's law (a) through its own exported umat_ and the host
#     gives the native homogeneous biaxial response to 1e-10 (1 and 2 ranks);
#  4. the project's element through its own exported uel_ and the UEL host
#     gives the native biaxial response with a soft zone (curvature, couple
#     stresses) to 1e-10, on 1 and 2 ranks;
#  5. a UMAT that sets PNEWDT = 0.5 on large increments makes the run cut
#     back and still end on the closed form;
#  6. a UMAT that writes NaN at element 3, point 2 stops the run with exit 3
#     and a message naming them, on 1 and 2 ranks;
#  7. a missing library is refused with exit 2 naming the entry.
# Usage: abaqus_fe.sh COSSERAT SOURCE_DIR TEST_UMATS_LIBRARY
set -u
exe="$1"
source_dir="$2"
umats="$3"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
run() { # ranks directory args...
  local n=$1 dir=$2
  shift 2
  mpirun -np "$n" "$exe" "$@" --set "Output/Directory=$work/$dir" --quiet \
    > "$work/$dir.log" 2> "$work/$dir.err" || fail "$dir: $(tail -n 3 "$work/$dir.err" "$work/$dir.log")"
}
same() { # a b what: every number to 1e-10 relative (1e-12 absolute); the
  # separators include the comma, or numdiff compares whole CSV lines as text
  numdiff -q -s ' \t\n,' -r 1e-10 -a 1e-12 "$1" "$2" > /dev/null || {
    numdiff -s ' \t\n,' -r 1e-10 -a 1e-12 "$1" "$2" | head -20
    fail "$3"
  }
}
layer="$source_dir/tests/abaqus/periodic_shear_elastic.prm"
umat=(--set "Material/Law=abaqus umat" --set "Material/Abaqus umat/Library=$umats")

# 1. elastic UMAT = law (c)
elastic=("${umat[@]}" --set "Material/Abaqus umat/Material name=ELASTIC"
         --set "Material/Abaqus umat/Properties=23333.333333333332, 0.16666666666666666"
         --set "Material/Abaqus umat/Number of state variables=0"
         --set "Material/Abaqus umat/Void ratio state variable=0"
         --set "Material/Abaqus umat/Micropolar shear modulus from=given"
         --set "Material/Abaqus umat/Micropolar shear modulus=10000")
run 1 native "$layer"
run 1 elastic1 "$layer" "${elastic[@]}"
run 2 elastic2 "$layer" "${elastic[@]}"
for r in elastic1 elastic2; do
  for f in response.csv profile.csv; do
    same "$work/native/$f" "$work/$r/$f" "$r/$f differs from law (c)"
  done
done
# the boundary layer is there: omega is zero at the walls and not inside
awk -F, 'NR > 1 && ($1 > 0.9 && $1 < 1.1) { w = $4 } END { exit !(w < -1e-3) }' \
  "$work/native/profile.csv" || fail "no rotation inside the layer"
echo "1. elastic UMAT through the host = law (c) to 1e-10 (response and profile, 1 and 2 ranks)"

# 2. von Mises in homogeneous simple shear against the closed form
vm=("${umat[@]}" --set "Material/Abaqus umat/Material name=VONMISES"
    --set "Material/Abaqus umat/Properties=20000, 0.3, 60, 2000"
    --set "Material/Abaqus umat/Number of state variables=13"
    --set "Material/Abaqus umat/Void ratio state variable=0"
    --set "Material/Abaqus umat/State variable names=eqps, ep11, ep22, ep33, ep12, s6, s7, s8, s9, s10, s11, s12, s13"
    --set "Material/Abaqus umat/Initial state variables=0, 0, 0, 0, 0, 6, 7, 8, 9, 10, 11, 12, 13"
    --set "Periodic shear/Boundary rotation=free" --set "Periodic shear/Shear strain=0.02")
closed_form() { # response.csv: shear_stress = tau(shear_strain), normal stress -100
  awk -F, 'BEGIN { E = 20000; nu = 0.3; sy = 60; H = 2000; G = E / (2 * (1 + nu))
                   ty = sy / sqrt(3); gy = ty / G; Gt = G * H / (3 * G + H) }
    NR > 1 { g = $2; t = g <= gy ? G * g : ty + Gt * (g - gy); d = $3 - t; if (d < 0) d = -d
             if (d > 1e-8 * ty || $4 + 100 > 1e-8 || $4 + 100 < -1e-8) { bad++; print "row " NR ": " $3 " vs " t }
             last = g; n++ }
    END { if (bad > 0 || n < 5 || last < 0.0199) exit 1 }' "$1"
}
steps=(--set "Step control/Initial increment=0.05" --set "Step control/Maximum increment=0.05")
run 1 vm1 "$layer" "${vm[@]}" "${steps[@]}"
run 2 vm2 "$layer" "${vm[@]}" "${steps[@]}"
closed_form "$work/vm1/response.csv" || fail "von Mises (1 rank) is not the closed form"
closed_form "$work/vm2/response.csv" || fail "von Mises (2 ranks) is not the closed form"
last_vtu=$(ls "$work/vm1"/solution_*.0.vtu | tail -1)
for name in eqps ep12 s13 umat_shear_modulus; do
  grep -q "Name=\"$name\"" "$last_vtu" || fail "no cell field $name in $last_vtu"
done
echo "2. von Mises UMAT: closed form tau(gamma) to 1e-8 on 1 and 2 ranks; STATEV as named VTU fields"

# the same interrupted by SIGINT after a checkpoint and restarted
long=("${vm[@]}" --set "Step control/Initial increment=0.004" --set "Step control/Maximum increment=0.004"
      --set "Step control/Minimum increment=0.001"
      --set "Postprocess/fields/Every=0" --set "Output/Checkpoint every steps=5")
"$exe" "$layer" "${long[@]}" --set "Output/Directory=$work/whole" --quiet > "$work/whole.log" 2>&1 \
  || fail "uninterrupted von Mises run: $(tail -n 3 "$work/whole.log")"
"$exe" "$layer" "${long[@]}" --set "Output/Directory=$work/interrupted" --quiet > "$work/interrupted.log" 2>&1 &
pid=$!
# wait for a checkpoint past yield (gamma_y = 0.0045 at step 57), so that
# the plastic STATEV must come back from it
for _ in $(seq 1 3000); do
  s=$(awk '/^step/ { print $2 }' "$work/interrupted/checkpoint/info.txt" 2> /dev/null)
  [ -n "$s" ] && [ "$s" -ge 60 ] && break
  kill -0 $pid 2> /dev/null || break
  sleep 0.01
done
kill -INT $pid 2> /dev/null
wait $pid
status=$?
[ $status -eq 130 ] || fail "SIGINT gave exit $status (the run of 250 steps ended before the signal?)"
step=$(awk '/^step/ { print $2 }' "$work/interrupted/checkpoint/info.txt")
"$exe" "$layer" "${long[@]}" --set "Output/Directory=$work/interrupted" --restart "$work/interrupted" --quiet \
  > "$work/interrupted2.log" 2>&1 || fail "restart: $(tail -n 3 "$work/interrupted2.log")"
grep -q "restart 1 from" "$work/interrupted2.log" || fail "no restart line: $(cat "$work/interrupted2.log")"
[ "$step" -ge 60 ] && [ "$step" -lt 250 ] || fail "checkpoint at step $step, not in the plastic range"
same "$work/whole/response.csv" "$work/interrupted/response.csv" "the restarted von Mises run differs"
echo "   SIGINT after the checkpoint at step $step, restart: the response of the uninterrupted run"

# 3. exported umat_ (law (a)) = the native law, homogeneous biaxial test
biaxial="$source_dir/parameters/biaxial.prm"
small=(--set "Biaxial test/Width=5" --set "Biaxial test/Height=10" --set "Biaxial test/Mesh size=2.5"
       --set "Biaxial test/Soft zone size=0" --set "Biaxial test/Axial strain=-0.02"
       --set "Path following/Control=displacement" --set "Newton/Freeze material substeps=false"
       --set "Newton/Force tolerance=1e-12" --set "Newton/Moment tolerance=1e-12"
       --set "Step control/Initial increment=0.1" --set "Step control/Maximum increment=0.1"
       --set "Postprocess/fields/Every=0" --set "Output/Plot=false")
run 1 biax_native "$biaxial" "${small[@]}"
host=(--set "Material normal/Law=abaqus umat" --set "Material soft/Law=abaqus umat")
run 1 biax_umat1 "$biaxial" "${small[@]}" "${host[@]}"
run 2 biax_umat2 "$biaxial" "${small[@]}" "${host[@]}"
same "$work/biax_native/response.csv" "$work/biax_umat1/response.csv" "exported umat_ (1 rank)"
same "$work/biax_native/response.csv" "$work/biax_umat2/response.csv" "exported umat_ (2 ranks)"
echo "3. law (a) through the exported umat_ = the native law to 1e-10 (biaxial, 1 and 2 ranks)"

# 4. exported uel_ = the native element, with a soft zone
soft=(--set "Biaxial test/Width=10" --set "Biaxial test/Height=20" --set "Biaxial test/Mesh size=1.25"
      --set "Biaxial test/Soft zone size=2.5" --set "Biaxial test/Soft zone y=5"
      --set "Biaxial test/Axial strain=-0.03" --set "Path following/Control=displacement"
      --set "Newton/Freeze material substeps=false" --set "Newton/Force tolerance=1e-11"
      --set "Newton/Moment tolerance=1e-11" --set "Postprocess/fields/Every=0" --set "Output/Plot=false")
uel=(--set "Element/Type=abaqus uel"
     --set "Element/Abaqus uel/Properties=1, 1, 200, 35, 10, 0.2, 0.6, 0, 0, 0, 0, 0, 0, 1, 1, 0; 1, 1, 180, 30, 10, 0.2, 0.6, 0, 0, 0, 0, 0, 0, 1, 1, 0")
run 1 uel_native "$biaxial" "${soft[@]}"
run 1 uel1 "$biaxial" "${soft[@]}" "${uel[@]}"
run 2 uel2 "$biaxial" "${soft[@]}" "${uel[@]}"
same "$work/uel_native/response.csv" "$work/uel1/response.csv" "exported uel_ (1 rank)"
same "$work/uel_native/response.csv" "$work/uel2/response.csv" "exported uel_ (2 ranks)"
echo "4. the seed's element through the exported uel_ and the UEL host = the native element to 1e-10 (1 and 2 ranks)"

# 5. PNEWDT = 0.5 on increments of the shear strain above 1.5e-3
cut=("${umat[@]}" --set "Material/Abaqus umat/Material name=CUT"
     --set "Material/Abaqus umat/Properties=23333.333333333332, 0.16666666666666666, 1.5e-3"
     --set "Material/Abaqus umat/Number of state variables=1"
     --set "Material/Abaqus umat/Void ratio state variable=0"
     --set "Periodic shear/Boundary rotation=free")
run 1 cut "$layer" "${cut[@]}"
cutbacks=$(grep -o '[0-9]* cutbacks' "$work/cut/summary.txt" | awk '{ print $1 }')
[ "${cutbacks:-0}" -ge 1 ] || fail "no cutback with PNEWDT = 0.5: $(cat "$work/cut/summary.txt")"
awk -F, 'NR > 1 { d = $3 - 10000 * $2; if (d < 0) d = -d; if (d > 1e-8) bad++; last = $2 }
  END { exit !(bad == 0 && last > 0.0099) }' "$work/cut/response.csv" \
  || fail "the cut-back run does not end on tau = G gamma"
echo "5. PNEWDT = 0.5: $cutbacks cutbacks, and the run ends on tau = G gamma"

# 6. NaN at element 3, point 2: exit 3 naming them
nan=("${umat[@]}" --set "Material/Abaqus umat/Material name=NAN"
     --set "Material/Abaqus umat/Properties=23333.333333333332, 0.16666666666666666, 3, 2"
     --set "Material/Abaqus umat/Number of state variables=0"
     --set "Material/Abaqus umat/Void ratio state variable=0")
for n in 1 2; do
  mpirun -np $n "$exe" "$layer" "${nan[@]}" --set "Output/Directory=$work/nan$n" --quiet \
    > "$work/nan$n.log" 2> "$work/nan$n.err"
  status=$?
  [ $status -eq 3 ] || fail "NaN on $n rank(s): exit $status, not 3"
  grep -q "element 3, point 2 at (.*): the UMAT returned a non-finite" "$work/nan$n.err" \
    || fail "NaN on $n rank(s): the message does not name element 3, point 2: $(cat "$work/nan$n.err")"
done
echo "6. NaN: exit 3, '$(grep -o 'element 3, point 2 at ([^)]*)' "$work/nan1.err")' on 1 and 2 ranks"

# 7. bad input before the run
"$exe" "$layer" "${umat[@]}" --set "Material/Abaqus umat/Library=$work/none.so" \
  --set "Output/Directory=$work/bad" > "$work/bad.log" 2>&1
status=$?
[ $status -eq 2 ] && grep -q "Material/Abaqus umat/Library" "$work/bad.log" \
  || fail "missing library: exit $status, $(cat "$work/bad.log")"
"$exe" "$biaxial" "${small[@]}" --set "Element/Type=abaqus uel" \
  --set "Element/Abaqus uel/Symbol=nothing_" --set "Output/Directory=$work/bad2" > "$work/bad2.log" 2>&1
status=$?
[ $status -eq 2 ] && grep -q "Element/Abaqus uel/Library" "$work/bad2.log" \
  || fail "missing UEL symbol: exit $status, $(cat "$work/bad2.log")"
echo "7. missing library or symbol: exit 2 naming the entry"
echo PASS

#!/usr/bin/env bash
# Every shipped finite-element input runs on 1 and on 2 MPI ranks (coarse
# meshes, 12 steps), each run under a time limit, so that a deadlock
# between the ranks fails the test instead of hanging it; the responses of 1
# and 2 ranks agree to 1e-6 (relative to the largest value of each column).
# Usage: cosserat_shipped_inputs.sh COSSERAT SOURCE_DIR [SECONDS_PER_RUN]
set -u
exe="$1"
source_dir="$2"
limit="${3:-240}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
common=(--set "Output/Plot=false" --set "Postprocess/fields/Every=0" --set "Step control/Maximum steps=12" --quiet)

# one line per shipped input: name, file, then its coarse settings
inputs=(
  "biaxial|biaxial.prm|Biaxial test/Mesh size=2.5|Biaxial test/Axial strain=-0.006"
  "loose_layer|biaxial_loose_layer.prm|Biaxial test/Mesh size=4.5|Biaxial test/Width=40.5|Biaxial test/Height=139.5|Biaxial test/Axial strain=-0.004"
  "periodic_shear|periodic_shear.prm|Periodic shear/Mesh size=0.5|Periodic shear/Shear strain=0.01"
  "simple_shear|simple_shear_rigid_plate.prm|Simple shear/Mesh size=5|Simple shear/Shear strain=0.02"
)
shipped=$(cd "$source_dir/parameters" && grep -l "^set Problem" ./*.prm | sed 's|^\./||' | sort)
listed=$(for i in "${inputs[@]}"; do echo "$i" | cut -d'|' -f2; done | sort)
[ "$shipped" = "$listed" ] || fail "the shipped FE inputs ($(echo $shipped)) are not those tested ($(echo $listed))"

for entry in "${inputs[@]}"; do
  IFS='|' read -r -a f <<<"$entry"
  name=${f[0]}
  args=("$source_dir/parameters/${f[1]}" "${common[@]}")
  for s in "${f[@]:2}"; do args+=(--set "$s"); done
  for n in 1 2; do
    start=$(date +%s)
    timeout -k 10 "$limit" mpirun -np $n "$exe" "${args[@]}" --set "Output/Directory=$work/${name}_$n" \
      > "$work/${name}_$n.log" 2>&1
    status=$?
    seconds=$(( $(date +%s) - start ))
    if [ $status -eq 124 ] || [ $status -eq 137 ]; then
      fail "$name on $n rank(s): no end within $limit s (a hang?): $(tail -2 "$work/${name}_$n.log")"
      continue
    fi
    [ $status -eq 0 ] || { fail "$name on $n rank(s): exit $status: $(tail -3 "$work/${name}_$n.log")"; continue; }
    rows=$(( $(wc -l < "$work/${name}_$n/response.csv") - 1 ))
    [ "$rows" -ge 2 ] || fail "$name on $n rank(s): only $rows rows"
    echo "$name on $n rank(s): $rows rows in $seconds s"
  done
  [ -s "$work/${name}_1/response.csv" ] && [ -s "$work/${name}_2/response.csv" ] || continue
  paste -d, "$work/${name}_1/response.csv" "$work/${name}_2/response.csv" | awk -F, -v name="$name" '
    NR == 1 { next }
    { n = NF / 2
      for (i = 2; i <= n; ++i) { a[NR, i] = $i; b[NR, i] = $(i + n); s = $i < 0 ? -$i : $i; if (s > scale[i]) scale[i] = s }
      last = NR }
    END {
      if (n * 2 != NF) { print name ": the two responses have different columns"; exit 1 }
      for (r = 2; r <= last; ++r) for (i = 2; i <= n; ++i) {
        d = a[r, i] - b[r, i]; if (d < 0) d = -d
        if (d > 1e-6 * (scale[i] > 1e-12 ? scale[i] : 1)) { bad++; if (bad < 4) print name ": row " r " column " i ": " a[r, i] " vs " b[r, i] } }
      exit bad > 0 }' || fail "$name: 1 and 2 ranks differ"
  [ "$(wc -l < "$work/${name}_1/response.csv")" -eq "$(wc -l < "$work/${name}_2/response.csv")" ] \
    || fail "$name: 1 and 2 ranks took different numbers of steps"
done
[ "$failures" -eq 0 ] && echo "cosserat_shipped_inputs: every shipped input runs on 1 and 2 ranks alike"
exit $((failures > 0))

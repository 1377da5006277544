#!/usr/bin/env bash
# The same input gives the same numbers: a biaxial run through the peak and
# on under arc-length control, twice on 2 MPI ranks with each linear solver
# (MUMPS, GMRES + ML), writes the same response.csv, steps.csv,
# localization.csv and fields byte for byte.
set -u
exe="$1"
source_dir="$2"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
opts=(--set "Biaxial test/Mesh size=${MESH:-1.25}" --set "Biaxial test/Axial strain=${STRAIN:--0.065}"
      --set "Path following/Control=arc length" --set "Postprocess/fields/Every=10"
      --set "Output/Plot=false" --quiet)
status=0
for solver in direct amg; do
  for k in 1 2; do
    dir="$work/$solver$k"
    mpirun -np 2 "$exe" "$source_dir/parameters/biaxial.prm" "${opts[@]}" \
      --set "Linear solver/Type=$solver" --set "Output/Directory=$dir" > "$dir.log" 2>&1 \
      || { echo "FAIL: $solver run $k: $(tail -3 "$dir.log")"; exit 1; }
  done
  a="$work/${solver}1" b="$work/${solver}2"
  rows=$(($(wc -l < "$a/response.csv") - 1))
  arc=$(awk -F, 'NR > 1 && $9 == 1 { n++ } END { print n + 0 }' "$a/response.csv")
  [ "$arc" -ge 3 ] || { echo "FAIL: $solver: only $arc arc-length steps, the run does not pass the peak"; status=1; }
  n_files=0
  for f in response.csv steps.csv localization.csv solution.pvd $(cd "$a" && ls solution_*.vtu solution_*.pvtu); do
    if ! cmp -s "$a/$f" "$b/$f"; then
      echo "FAIL: $solver: $f differs between two identical runs: $(cmp "$a/$f" "$b/$f" 2>&1 | head -1)"
      status=1
    fi
    n_files=$((n_files + 1))
  done
  echo "$solver on 2 ranks: $rows steps ($arc under arc length), $n_files files compared byte for byte"
done
exit $status

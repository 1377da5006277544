#!/usr/bin/env bash
# 1 and 2 MPI ranks give the same global response on a small biaxial test:
# to 1e-6 before the peak of sigma_1, and to 1e-3 after it (the same band).
set -u
exe="$1"
source_dir="$2"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
opts=(--set "Biaxial test/Mesh size=2.5" --set "Biaxial test/Axial strain=-0.08"
      --set "Linear solver/Type=direct" --set "Linear solver/Direct solver=Amesos_Mumps"
      --set "Path following/Control=displacement"
      --set "Postprocess/fields/Every=0" --set "Output/Plot=false")
for n in 1 2; do
  mpirun -np $n "$exe" "$source_dir/parameters/biaxial.prm" "${opts[@]}" \
    --set "Output/Directory=$work/np$n" > "$work/np$n.log" 2>&1 \
    || { echo "FAIL: run on $n rank(s): $(tail -5 "$work/np$n.log")"; exit 1; }
done
# compare sigma_1 and eps_vol row by row, relative to sigma_1's scale
paste -d, "$work/np1/response.csv" "$work/np2/response.csv" | awk -F, '
  NR == 1 { next }
  { n = NF / 2; s1[NR] = $3; s2[NR] = $(n + 3); v1[NR] = $5; v2[NR] = $(n + 5);
    if ($3 < peak) { peak = $3; peak_row = NR } last = NR }
  END {
    if (last < 10) { print "FAIL: only " last " rows"; exit 1 }
    for (r = 2; r <= last; ++r) {
      tol = r <= peak_row ? 1e-6 : 1e-3;
      ds = s1[r] - s2[r]; dv = v1[r] - v2[r]; if (ds < 0) ds = -ds; if (dv < 0) dv = -dv;
      if (ds > tol * -peak || dv > tol * 1e-2) { bad++; print "row " r ": " s1[r] " " s2[r] " " v1[r] " " v2[r] }
    }
    if (bad > 0) { print "FAIL: " bad " rows differ"; exit 1 }
    if (peak_row >= last) { print "FAIL: no peak of sigma_1 reached"; exit 1 }
    print "1 and 2 ranks agree on " last - 1 " steps (" peak_row - 1 " before the peak)"
  }'

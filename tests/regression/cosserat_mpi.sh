#!/usr/bin/env bash
# 1 and 2 MPI ranks give the same global response on a small biaxial test.
set -u
exe="$1"
source_dir="$2"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
opts=(--set "Biaxial test/Mesh size=2.5" --set "Biaxial test/Axial strain=-0.03"
      --set "Linear solver/Type=direct" --set "Linear solver/Direct solver=Amesos_Mumps"
      --set "Output/Every=0" --set "Output/Plot=false")
for n in 1 2; do
  mpirun -np $n "$exe" "$source_dir/parameters/biaxial.prm" "${opts[@]}" \
    --set "Output/Directory=$work/np$n" > "$work/np$n.log" 2>&1 \
    || { echo "FAIL: run on $n rank(s): $(tail -5 "$work/np$n.log")"; exit 1; }
done
# compare sigma_1 and eps_vol row by row (relative 1e-6 of sigma_1's scale)
paste -d, "$work/np1/response.csv" "$work/np2/response.csv" | awk -F, '
  NR == 1 { next }
  { n = NF / 2; ds = $3 - $(n + 3); dv = $5 - $(n + 5);
    if (ds < 0) ds = -ds; if (dv < 0) dv = -dv;
    s = $3 < 0 ? -$3 : $3;
    if (ds > 1e-6 * s || dv > 1e-8) { bad++; print "row " NR ": " $0 } rows++ }
  END { if (rows < 10 || bad > 0) { print "FAIL: " bad " rows differ of " rows; exit 1 }
        print "1 and 2 ranks agree on " rows " steps" }'

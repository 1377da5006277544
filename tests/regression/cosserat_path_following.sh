#!/usr/bin/env bash
# A biaxial specimen whose band is resolved (h = 0.625 mm, l = 1 mm) snaps
# back after the peak: displacement control stops at the turning point,
# arc-length control passes it (the stress ratio drops by more than 0.1 below where
# displacement control stopped, within
# 0.1 % of axial strain of where displacement control stopped, and the run
# reaches its target), and 1 and 2 MPI ranks trace the same path (1e-6 up to
# the switch to arc length, the same end state to 1e-3).
set -u
exe="$1"
source_dir="$2"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# the target lies just past the end of the snap-back (eps1 = -0.0503), far
# enough for the hardening branch behind it; the increments are those of
# the shipped input's -0.06 in strain (0.0006 first, 0.0012 at most)
target=-0.053
opts=(--set "Biaxial test/Mesh size=0.625" --set "Biaxial test/Axial strain=$target"
      --set "Step control/Initial increment=0.011320754717" --set "Step control/Maximum increment=0.022641509434"
      --set "Material normal/Internal length=1" --set "Material soft/Internal length=1"
      --set "Linear solver/Type=direct" --set "Postprocess/fields/Every=0" --set "Output/Plot=false")
run() { # name ranks control
  mpirun -np "$2" "$exe" "$source_dir/parameters/biaxial.prm" "${opts[@]}" \
    --set "Path following/Control=$3" --set "Output/Directory=$work/$1" > "$work/$1.log" 2>&1
}
run displacement 1 displacement
status=$?
[ "$status" -eq 3 ] || { echo "FAIL: displacement control exited $status, expected 3 (stopped at the turning point)"; tail -5 "$work/displacement.log"; exit 1; }
run arc1 1 "arc length" || { echo "FAIL: arc length on 1 rank: $(tail -3 "$work/arc1.log")"; exit 1; }
run arc2 2 "arc length" || { echo "FAIL: arc length on 2 ranks: $(tail -3 "$work/arc2.log")"; exit 1; }

# displacement control ends at the turning point
read -r e_stop r_stop < <(awk -F, 'NR > 1 { e = $2; r = $7 } END { print e, r }' "$work/displacement/response.csv")
echo "displacement control stops at eps1 = $e_stop, stress ratio $r_stop"

# arc length: target reached, and the steep drop behind the turning point traced
awk -F, -v e_stop="$e_stop" -v r_stop="$r_stop" -v target="$target" 'NR == 1 { next }
  { e[NR] = $2; r[NR] = $7; last = NR; if ($7 > peak) { peak = $7; at = NR } }
  END {
    if (e[last] > target + 1e-9) { print "FAIL: arc length ended at " e[last] ", not at the target " target; exit 1 }
    low = peak
    for (i = at + 1; i <= last; ++i)
      if (r[i] < low) { low = r[i]; e_low = e[i] }
    if (low > r_stop - 0.1) { print "FAIL: after the peak the ratio only falls to " low " (displacement control stopped at " r_stop ")"; exit 1 }
    d = e_low - e_stop; if (d < 0) d = -d
    if (d > 0.001) { print "FAIL: the drop to " low " lies at eps1 = " e_low ", not at the turning point " e_stop; exit 1 }
    print "arc length: peak " peak ", drop to " low " at eps1 = " e_low ", end at " e[last] " with ratio " r[last]
  }' "$work/arc1/response.csv" || exit 1

# 1 versus 2 ranks: the same displacement-controlled rows, the same end state
paste -d, "$work/arc1/response.csv" "$work/arc2/response.csv" | awk -F, '
  NR == 1 { next }
  { n = NF / 2; s1 = $3; s2 = $(n + 3)
    if ($9 != 0 || $(n + 9) != 0) exit
    d = s1 - s2; if (d < 0) d = -d
    if (d > 1e-6 * (s1 < 0 ? -s1 : s1)) { print "FAIL: row " NR ": " s1 " vs " s2; bad = 1; exit 1 }
    ++rows }
  END { if (bad) exit 1; if (rows < 10) { print "FAIL: only " rows " rows compared"; exit 1 }
        print "1 and 2 ranks agree to 1e-6 on the " rows " rows before arc-length control" }' || exit 1
last1=$(tail -1 "$work/arc1/response.csv" | cut -d, -f3)
last2=$(tail -1 "$work/arc2/response.csv" | cut -d, -f3)
awk -v a="$last1" -v b="$last2" 'BEGIN { d = a - b; if (d < 0) d = -d; if (d > 1e-3 * (a < 0 ? -a : a)) { print "FAIL: end states differ: " a " vs " b; exit 1 }
  print "end state: sigma_1 = " a " (1 rank), " b " (2 ranks)" }'

#!/bin/bash
# Paired benchmark of the DEM engine of two git revisions (or the work tree):
#   dem/benchmarks/paired_engines.sh REV_A REV_B|worktree [ROUNDS] [PARTICLES]
# Builds both engines (dem/engine/simulation.cc and generation.cc, -O3 as the
# Release build) into one program under the namespaces cosserat_A and
# cosserat_B, checks that they give bit-for-bit equal results, and times them
# alternately on the same state. One compile at a time (nice, one core).
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags="-O3 -fopenmp -ffp-contract=off -std=gnu++17"
for side in A B; do
  rev=$([ $side = A ] && echo "$1" || echo "$2")
  mkdir -p "$work/$side"
  if [ "$rev" = worktree ]; then
    mkdir -p "$work/$side/dem" && cp -r "$root/dem/engine" "$work/$side/dem/"
    cp -r "$root/common" "$work/$side/"
  else
    git -C "$root" archive "$rev" dem/engine common | tar -x -C "$work/$side"
  fi
  for f in simulation contact_model fixes generation contact_batch_lanes2 contact_batch_lanes4 kick_drift_lanes4; do
    src="$work/$side/dem/engine/$f.cc"
    [ -f "$src" ] || continue # revisions before the SIMD kernels
    extra="-DCOSSERAT_DEM_HAVE_LANES4=1"
    [[ $f = *_lanes4 ]] && extra="$extra -mavx2"
    nice g++ $flags $extra -Dcosserat=cosserat_$side -I"$work/$side" \
      -c "$src" -o "$work/${side}_$f.o"
  done
  # The engine of this side first; benchmark_packing.h from the work tree.
  nice g++ $flags -Dcosserat=cosserat_$side "-DPAIRED_NAME(x)=${side}_##x" -I"$work/$side" -I"$root" \
    -c "$root/dem/benchmarks/paired_engine_driver.cc" -o "$work/${side}_driver.o"
done
nice g++ $flags "$root/dem/benchmarks/paired_engines_main.cc" "$work"/*.o -o "$work/paired"
OMP_WAIT_POLICY=passive "$work/paired" "${3:-15}" "${4:-20000}"

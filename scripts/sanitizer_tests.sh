#!/usr/bin/env bash
# Address and undefined-behaviour sanitizers (Debug, -fsanitize=address,undefined)
# over the material, material-point, UMAT host and DEM tests and the randomized material
# stress test with 100,000 samples; with --fe also a small run of the FE
# biaxial and periodic-shear problems (the FE library in Debug takes about
# ten more minutes to build on two cores, so CI runs without it).
# Builds in ./build-sanitize. Usage: bash scripts/sanitizer_tests.sh [--fe] [JOBS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
with_fe=0
if [ "${1:-}" = "--fe" ]; then with_fe=1; shift; fi
jobs=${1:-$(nproc)}
build="$root/build-sanitize"
# -O1 for the targets without deal.II (material core, DEM engine), which get
# no optimisation in Debug builds otherwise; deal.II's targets keep its flags
flags="-O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCOSSERAT_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" > "$build/configure.log" 2>&1 \
  || { cat "$build/configure.log"; exit 1; }
targets=(material_tests law_tests point_tests dem_tests umat_host_tests)
[ $with_fe = 1 ] && targets+=(cosserat)
cmake --build "$build" -j "$jobs" --target "${targets[@]}"
# Leaks of MPI and Trilinos at exit are not ours; every other finding fails.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export COSSERAT_STRESS_SAMPLES=100000 OMP_WAIT_POLICY=passive
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# every test of the targets built, by label: a new law's tests (test_law_*.cc,
# in material_tests) are sanitized without editing this script; the DEM
# studies and the longest DEM runs (the LAMMPS calibration: a minute of lmp on
# 2 ranks) stay in the normal suite
ctest --test-dir "$build" --output-on-failure -j "$jobs" -L '^(material|dem)$' \
  -E 'Study|ACalibrationFromLammps' --timeout 600
if [ $with_fe = 0 ]; then
  echo "sanitizer_tests: no finding"
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
exe="$build/apps/cosserat"
"$exe" "$root/parameters/biaxial.prm" --set "Biaxial test/Mesh size=2.5" \
  --set "Biaxial test/Axial strain=-0.02" --set "Output/Plot=false" \
  --set "Output/Directory=$work/biaxial" --quiet > "$work/biaxial.log" 2>&1 \
  || { tail -20 "$work/biaxial.log"; exit 1; }
"$exe" "$root/parameters/periodic_shear.prm" --set "Periodic shear/Mesh size=0.5" \
  --set "Periodic shear/Shear strain=0.02" --set "Output/Plot=false" \
  --set "Output/Directory=$work/periodic" --quiet > "$work/periodic.log" 2>&1 \
  || { tail -20 "$work/periodic.log"; exit 1; }
echo "sanitizer_tests: no finding"

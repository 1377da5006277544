#!/usr/bin/env bash
# Run one reference test (tests/regression/reference/NAME.test) and compare
# its outputs with the stored references NAME.<file> by numdiff, in the way of
# deal.II's tests/ and ASPECT's "# MPI: 2" headers. A .test file holds:
#   MPI: 2                                   ranks (1 runs without mpirun)
#   Input: parameters/biaxial.prm            a shipped input
#   Set: Biaxial test/Mesh size=2.5          any number of --set overrides
#   Compare: response.csv                    any number of output files
#   Tolerance: -r 1e-8 -a 1e-10              numdiff's options
# Usage: run_reference_test.sh COSSERAT NAME.test SOURCE_DIR [--update]
# With --update the references are rewritten from this run.
set -u
exe="$1"
test_file="$2"
source_dir="$3"
update="${4:-}"
name=$(basename "$test_file" .test)
dir=$(dirname "$test_file")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

field() { sed -n "s/^$1: *//p" "$test_file"; }
ranks=$(field MPI)
input=$(field Input)
tolerance=$(field Tolerance)
[ -n "$ranks" ] && [ -n "$input" ] || { echo "$test_file: needs 'MPI:' and 'Input:'"; exit 1; }
args=("$source_dir/$input" --set "Output/Directory=$work/out" --quiet)
while IFS= read -r s; do args+=(--set "$s"); done < <(field Set)
if [ "$ranks" -gt 1 ]; then
  run=(mpirun -np "$ranks" "$exe")
else
  run=("$exe")
fi
"${run[@]}" "${args[@]}" > "$work/log" 2>&1
status=$?
if [ $status -ne 0 ]; then
  echo "FAIL: $name: cosserat exited with $status"
  tail -20 "$work/log"
  exit 1
fi
failures=0
while IFS= read -r f; do
  reference="$dir/$name.$f"
  if [ "$update" = "--update" ]; then
    cp "$work/out/$f" "$reference"
    echo "updated $reference"
    continue
  fi
  [ -f "$reference" ] || { echo "FAIL: $name: no reference $reference"; failures=1; continue; }
  # shellcheck disable=SC2086
  if ! numdiff -q $tolerance "$reference" "$work/out/$f" > /dev/null; then
    echo "FAIL: $name: $f differs from $reference beyond '$tolerance':"
    # shellcheck disable=SC2086
    numdiff $tolerance "$reference" "$work/out/$f" | head -30
    failures=1
  fi
done < <(field Compare)
[ "$update" = "--update" ] && exit 0
[ $failures -eq 0 ] && echo "$name: outputs agree with the references ($tolerance)"
exit $failures

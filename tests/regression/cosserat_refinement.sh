#!/usr/bin/env bash
# Adaptive refinement of a small biaxial run (h = 2.5 mm, two levels):
#  1. it refines, and 1 and 2 MPI ranks give the same response.csv (1e-9)
#     and the same number of cells;
#  2. the finest cells hold the largest accumulated strain, and the refined
#     cells cover less than half of the specimen (tests/regression/
#     refinement_check.py reads the last step's VTU);
#  3. a 2-rank run stopped by SIGTERM after a checkpoint on the refined mesh
#     and restarted on 2 ranks ends with the same response.csv;
#  4. a Marked area fraction of 0 is refused with exit 2.
set -u
exe="$1"
source_dir="$2"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prm="$source_dir/parameters/biaxial.prm"
opts=(--set "Biaxial test/Mesh size=2.5" --set "Biaxial test/Axial strain=-0.05"
      --set "Adaptive refinement/Enabled=true" --set "Adaptive refinement/Maximum levels=2"
      --set "Output/Plot=false" --set "Output/Checkpoint every steps=3" --quiet)
fail() { echo "FAIL: $*"; exit 1; }
same() { # two response.csv files agree to 1e-9 (relative, all columns)
  paste -d, "$1" "$2" | awk -F, 'NR == 1 { next }
    { n = NF / 2; if (NF != 2 * n) { bad++; next }
      for (i = 1; i <= n; ++i) { d = $i - $(i + n); if (d < 0) d = -d
        s = $i < 0 ? -$i : $i; if (s < 1) s = 1; if (d > 1e-9 * s) bad++ } }
    END { exit bad > 0 }' && [ "$(wc -l < "$1")" -eq "$(wc -l < "$2")" ]
}
cells() { grep -o 'refined [0-9]* cell(s) after step [0-9]*: [0-9]* -> [0-9]*' "$1" | tail -1 | awk '{ print $NF }'; }

mpirun -np 2 "$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/two" > "$work/two.log" 2>&1 \
  || fail "2 ranks: $(tail -3 "$work/two.log")"
"$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/one" > "$work/one.log" 2>&1 \
  || fail "1 rank: $(tail -3 "$work/one.log")"
n_two=$(cells "$work/two.log")
n_one=$(cells "$work/one.log")
[ -n "$n_two" ] || fail "the 2-rank run did not refine: $(tail -3 "$work/two.log")"
[ "$n_one" = "$n_two" ] || fail "1 rank ends with $n_one cells, 2 ranks with $n_two"
same "$work/one/response.csv" "$work/two/response.csv" || fail "1 and 2 ranks differ"
echo "refined from 400 to $n_two cells in $(grep -c 'refined [0-9]* cell' "$work/two.log") refinements; 1 and 2 ranks give the same $(($(wc -l < "$work/two/response.csv") - 1)) rows"

/usr/bin/python3 "$source_dir/tests/regression/refinement_check.py" "$work/two/solution.pvd" 2 \
  || fail "the refined cells are not where the strain is"

# SIGTERM after a checkpoint that follows a refinement, restart on 2 ranks
first=$(grep -o 'refined [0-9]* cell(s) after step [0-9]*' "$work/two.log" | head -1 | awk '{ print $NF }')
# (mpirun waits odls_base_sigkill_timeout after passing SIGTERM on)
OMPI_MCA_odls_base_sigkill_timeout=5 setsid mpirun -np 2 "$exe" "$prm" "${opts[@]}" \
  --set "Output/Directory=$work/cut" > "$work/cut.log" 2>&1 &
pid=$!
for _ in $(seq 1 2400); do
  s=$(awk '/^step/ { print $2 }' "$work/cut/checkpoint/info.txt" 2>/dev/null)
  [ -n "$s" ] && [ "$s" -ge $((first + 3)) ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
pkill -TERM -f -- "Output/Directory=$work/cut" 2>/dev/null
wait $pid
[ -f "$work/cut/checkpoint/info.txt" ] || fail "no checkpoint after the refinement at step $first"
at=$(awk '/^step/ { print $2 }' "$work/cut/checkpoint/info.txt")
[ "$at" -gt "$first" ] || fail "the checkpoint (step $at) is not after the first refinement (step $first)"
[ "$(wc -l < "$work/cut/response.csv")" -lt "$(wc -l < "$work/two/response.csv")" ] \
  || fail "the run ended before SIGTERM: nothing restarted"
mpirun -np 2 "$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/cut" --restart "$work/cut" \
  > "$work/cut2.log" 2>&1 || fail "restart: $(tail -3 "$work/cut2.log")"
same "$work/two/response.csv" "$work/cut/response.csv" || fail "the restarted run differs"
echo "SIGTERM after the checkpoint at step $at (first refinement after step $first), restarted on 2 ranks: the same response.csv"

"$exe" "$prm" "${opts[@]}" --set "Adaptive refinement/Marked area fraction=0" \
  --set "Output/Directory=$work/bad" > "$work/bad.log" 2>&1
status=$?
[ "$status" -eq 2 ] && grep -q "Marked area fraction" "$work/bad.log" \
  || fail "Marked area fraction = 0: exit $status, $(tail -2 "$work/bad.log")"
[ ! -e "$work/bad" ] || fail "a refused input created its output directory"
echo PASS

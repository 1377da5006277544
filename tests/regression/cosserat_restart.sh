#!/usr/bin/env bash
# Checkpoint and restart of `cosserat`:
#  1. a 2-rank biaxial run killed with SIGKILL after a checkpoint in the
#     arc-length phase, restarted on 2 ranks, gives the response.csv of the
#     uninterrupted run to 1e-10 (relative), and every file named by the
#     pvd/pvtu indices of the killed run is complete;
#  2. SIGTERM to the ranks: "interrupted at step N" on stderr, a checkpoint;
#     restarted on 1 rank (repartitioned), the rows up to the interruption are
#     the same and the rest agrees to 1e-3 (1 and 2 ranks pick the same band);
#  3. a restart with changed parameters, without a checkpoint, or with
#     --overwrite is refused with exit 2;
#  4. SIGINT to a 1-rank run: exit 130, and the restart completes it.
set -u
exe="$1"
source_dir="$2"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prm="$source_dir/parameters/biaxial.prm"
opts=(--set "Biaxial test/Mesh size=1.25" --set "Output/Checkpoint every steps=3"
      --set "Output/Plot=false" --quiet)
fail() { echo "FAIL: $*"; exit 1; }

# rows of two response CSVs agree to a relative tolerance (all columns)
compare() { # file_a file_b tolerance first_row_with_loose_tolerance loose_tolerance
  paste -d, "$1" "$2" | awk -F, -v tol="$3" -v from="${4:-100000}" -v loose="${5:-0}" '
    NR == 1 { next }
    { n = NF / 2; t = NR >= from ? loose : tol
      for (i = 1; i <= n; ++i) { a = $i; b = $(i + n); d = a - b; if (d < 0) d = -d
        s = (a < 0 ? -a : a); if (s < 1) s = 1
        if (d > t * s) { bad++; if (bad < 5) print "row " NR " column " i ": " a " vs " b } } }
    END { if (bad > 0) { print bad " values differ"; exit 1 } }'
}
wait_for_checkpoint() { # dir minimum_step pid
  for _ in $(seq 1 1200); do
    if [ -f "$1/checkpoint/info.txt" ]; then
      s=$(awk '/^step/ { print $2 }' "$1/checkpoint/info.txt")
      [ -n "$s" ] && [ "$s" -ge "$2" ] && return 0
    fi
    kill -0 "$3" 2>/dev/null || return 1
    sleep 0.05
  done
  return 1
}

# the uninterrupted run
mpirun -np 2 "$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/a" > "$work/a.log" 2>&1 \
  || fail "uninterrupted run: $(tail -3 "$work/a.log")"
rows_a=$(wc -l < "$work/a/response.csv")
grep -q ',1,' "$work/a/response.csv" || fail "the reference run never switched to arc length"

# 1. SIGKILL after the checkpoint at step 30 (arc length from step 28 on)
setsid mpirun -np 2 "$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/b" \
  > "$work/b.log" 2>&1 &
pid=$!
wait_for_checkpoint "$work/b" 30 $pid || fail "no checkpoint at step >= 30: $(tail -3 "$work/b.log")"
# the ranks run in their own process groups: kill them and mpirun
pkill -9 -f -- "Output/Directory=$work/b" 2>/dev/null
wait $pid 2>/dev/null
sleep 0.5
pgrep -f -- "Output/Directory=$work/b" > /dev/null && fail "a rank survived kill -9"
rows_b=$(wc -l < "$work/b/response.csv")
# a kill during the swap of two checkpoints leaves checkpoint.new/ or .previous/
for d in checkpoint checkpoint.new checkpoint.previous; do
  [ -f "$work/b/$d/info.txt" ] && { killed_at=$(awk '/^step/ { print $2 }' "$work/b/$d/info.txt"); break; }
done
[ "$rows_b" -lt "$rows_a" ] || fail "the run ended before the kill ($rows_b rows): no kill tested"
# every file the killed run's indices name is complete
for pvtu in $(grep -o 'solution_[0-9]*\.pvtu' "$work/b/solution.pvd"); do
  [ -f "$work/b/$pvtu" ] || fail "solution.pvd names $pvtu, which is missing"
  tail -c 200 "$work/b/$pvtu" | grep -q '</VTKFile>' || fail "$pvtu is truncated"
  for piece in $(grep -o 'solution_[0-9]*\.[0-9]*\.vtu' "$work/b/$pvtu"); do
    tail -c 200 "$work/b/$piece" | grep -q '</VTKFile>' || fail "$piece is truncated"
  done
done
mpirun -np 2 "$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/b" --restart "$work/b" \
  > "$work/b2.log" 2>&1 || fail "restart: $(tail -3 "$work/b2.log")"
grep -q "restart 1 from" "$work/b2.log" || fail "no restart line in the log"
[ "$(wc -l < "$work/b/response.csv")" -eq "$rows_a" ] || fail "restarted run has $(wc -l < "$work/b/response.csv") rows, the uninterrupted $rows_a"
compare "$work/a/response.csv" "$work/b/response.csv" 1e-10 || fail "killed and restarted run differs from the uninterrupted one"
cmp -s "$work/a/response.csv" "$work/b/response.csv" && identical=" (identical files)" || identical=""
echo "kill -9 after the checkpoint at step $killed_at, $((rows_b - 1)) rows written; restart on 2 ranks: $((rows_a - 1)) rows agree to 1e-10$identical"

# 2. SIGTERM to mpirun and both ranks after the checkpoint at step 9; mpirun
# kills the ranks odls_base_sigkill_timeout (1 s) after it passed the signal
# on, less than a step of this mesh on a busy machine: 15 s here (mpirun
# sleeps that long even when the ranks are gone)
OMPI_MCA_odls_base_sigkill_timeout=15 setsid mpirun -np 2 "$exe" "$prm" "${opts[@]}" \
  --set "Output/Directory=$work/c" > "$work/c.log" 2> "$work/c.err" &
pid=$!
wait_for_checkpoint "$work/c" 9 $pid || fail "no checkpoint at step >= 9"
pkill -TERM -f -- "Output/Directory=$work/c" 2>/dev/null
wait $pid
status=$?
# each rank exits with 143; mpirun itself reports a failure with its own code
[ "$status" -ne 0 ] || fail "SIGTERM gave exit 0"
grep -q "interrupted at step" "$work/c.err" || fail "no 'interrupted at step' on stderr"
# the command that continues it, with mpirun and the file, without Output entries
grep -q "by SIGTERM (under mpirun this is also how a Ctrl-C reaches the ranks)" "$work/c.err" \
  || fail "the SIGTERM under mpirun is not explained: $(cat "$work/c.err")"
grep -q "'mpirun -np 2 $exe $prm --set \"Biaxial test/Mesh size=1.25\" --restart $work/c' continues" \
  "$work/c.err" || fail "no restart command with mpirun -np 2: $(grep interrupted "$work/c.err")"
step_c=$(awk '/^step/ { print $2 }' "$work/c/checkpoint/info.txt")
rows_c=$(wc -l < "$work/c/response.csv")
[ "$rows_c" -eq $((step_c + 2)) ] || fail "response.csv has $rows_c lines, the checkpoint is at step $step_c"
"$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/c" --restart "$work/c" \
  > "$work/c2.log" 2>&1 || fail "restart on 1 rank: $(tail -3 "$work/c2.log")"
grep -q "written by 2 rank(s), this run has 1" "$work/c2.log" || fail "no repartition note"
compare "$work/a/response.csv" "$work/c/response.csv" 1e-10 $((step_c + 3)) 1e-3 \
  || fail "SIGTERM and 1-rank restart differ from the uninterrupted run"
echo "SIGTERM at step $step_c: restart on 1 rank agrees (1e-3 after the restart)"

# SIGINT to a run without mpirun: exit 130, then the restart completes it
"$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/h" > "$work/h.log" 2> "$work/h.err" &
pid=$!
wait_for_checkpoint "$work/h" 3 $pid || fail "no checkpoint at step >= 3 (1 rank)"
kill -INT $pid
wait $pid
status=$?
[ "$status" -eq 130 ] || fail "SIGINT gave exit $status, not 130"
grep -q "by SIGINT; the output holds the last converged step, and '$exe $prm --set" "$work/h.err" \
  || fail "the restart command after SIGINT without mpirun: $(grep interrupted "$work/h.err")"
"$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/h" --restart "$work/h" \
  > "$work/h2.log" 2>&1 || fail "restart after SIGINT: $(tail -3 "$work/h2.log")"
[ "$(wc -l < "$work/h/response.csv")" -eq "$rows_a" ] || fail "restart after SIGINT: row count"
echo "SIGINT on 1 rank: exit 130, restart completes the run"

# 3. refusals
"$exe" "$prm" "${opts[@]}" --set "Output/Directory=$work/c" --restart "$work/c" \
  --set "Biaxial test/Confining pressure=200" > "$work/d.log" 2>&1
[ $? -eq 2 ] && grep -q "parameters differ" "$work/d.log" || fail "changed parameters not refused: $(cat "$work/d.log")"
"$exe" "$prm" "${opts[@]}" --restart "$work/nothing" > "$work/e.log" 2>&1
[ $? -eq 2 ] && grep -q "no such directory" "$work/e.log" || fail "missing restart dir: $(cat "$work/e.log")"
mkdir -p "$work/empty"
"$exe" "$prm" "${opts[@]}" --restart "$work/empty" > "$work/f.log" 2>&1
[ $? -eq 2 ] && grep -q "holds no checkpoint" "$work/f.log" || fail "restart without checkpoint: $(cat "$work/f.log")"
"$exe" "$prm" "${opts[@]}" --restart "$work/c" --overwrite > "$work/g.log" 2>&1
[ $? -eq 2 ] || fail "--restart with --overwrite accepted"
echo "refusals: changed parameters, missing directory, no checkpoint, --overwrite"
echo PASS

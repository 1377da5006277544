#!/usr/bin/env bash
# Faults that must never give a wrong result or lose data with exit 0:
#  1. an initial void ratio outside (e_min, e_c (1 + margin)) on every path
#     that sets one (the material's own constant in cosserat and
#     cosserat-point): exit 2, the entry named;
#  2. a damaged checkpoint (flipped bytes, a truncated or missing file) is
#     refused by --restart with exit 2 naming the file, before anything is
#     read; the earlier checkpoint is kept and --previous-checkpoint uses it;
#  3. a file-size limit (prlimit --fsize) during a run: exit 3 naming the
#     file and the reason, no .tmp left, the last good checkpoint kept and
#     restartable; a limit from the start: exit 3 before any step;
#  4. one run per directory: a second run, --overwrite or --restart into a
#     directory held by a live run is refused (exit 2, the holder named), a
#     stale lock of a killed run is reported and taken over; the same for
#     cosserat-point and cosserat-dem.
# Usage: cosserat_faults.sh COSSERAT COSSERAT-POINT SOURCE_DIR [COSSERAT-DEM]
set -u
exe=$1 point=$2 source_dir=$3 dem=${4:-}
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
prm="$source_dir/parameters/biaxial.prm"
coarse=(--set "Biaxial test/Mesh size=2.5" --set "Output/Plot=false" --set "Postprocess/fields/Every=0" --quiet)
small=("${coarse[@]}" --set "Biaxial test/Axial strain=-0.01")
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# expect STATUS PATTERN LOG [what]
expect() {
  if [ "$1" -ne "$2" ]; then
    fail "${5:-}: exit $2 instead of $1: $(tail -3 "$4")"
  elif ! grep -q -- "$3" "$4"; then
    fail "${5:-}: no '$3' in: $(tail -3 "$4")"
  fi
}
no_banner() { ! grep -q "TimerOutput objects finalize" "$1" || fail "$2: a TimerOutput banner"; }
wait_for() { # file pid
  for _ in $(seq 1 1200); do
    [ -e "$1" ] && return 0
    kill -0 "$2" 2> /dev/null || return 1
    sleep 0.05
  done
  return 1
}

# 1. void ratios out of range, also the material's own constant
vr=(--set "Material normal/Law=micropolar hypoplastic void ratio"
    --set "Material soft/Law=micropolar hypoplastic void ratio")
for e in 0.3 0.95; do
  "$exe" "$prm" "${small[@]}" "${vr[@]}" --set "Material normal/Initial void ratio=$e" \
    --set "Output/Directory=$work/vr$e" > "$work/vr$e.log" 2>&1
  expect 2 $? "Material normal/Initial void ratio" "$work/vr$e.log" "cosserat e0 = $e"
  grep -q "outside the range" "$work/vr$e.log" || fail "cosserat e0 = $e: no range in the message"
  [ -e "$work/vr$e" ] && fail "cosserat e0 = $e: an output directory was created"
  "$point" run "$source_dir/parameters/triaxial_compression.prm" \
    --set "Material/Law=micropolar hypoplastic void ratio" --set "Material/Initial void ratio=$e" \
    --set "Output/Directory=$work/pvr$e" > "$work/pvr$e.log" 2>&1
  expect 2 $? "Material/Initial void ratio" "$work/pvr$e.log" "cosserat-point e0 = $e"
done
echo "1. void ratios 0.3 and 0.95 (law (b): e_min = 0.5, e_c (1 + 0.1) = 0.88) refused by both programs"
# the memory estimate counts the address-space limit of the process
bash -c 'ulimit -v 800000; exec "$@"' -- "$exe" "$prm" --set "Biaxial test/Mesh size=0.3125" \
  --set "Output/Directory=$work/mem" > "$work/mem.log" 2>&1
expect 2 $? "set by 'Biaxial test/Mesh size'" "$work/mem.log" "a job above ulimit -v"
[ -e "$work/mem" ] && fail "the job above ulimit -v created its directory"

# 2. damaged checkpoints
ck=(--set "Output/Checkpoint every steps=2")
"$exe" "$prm" "${small[@]}" "${ck[@]}" --set "Output/Directory=$work/c" > "$work/c.log" 2>&1 \
  || fail "checkpointed run: $(tail -3 "$work/c.log")"
for f in manifest.txt state.bin mesh mesh.info mesh_fixed.data mesh_variable.data info.txt; do
  [ -s "$work/c/checkpoint/$f" ] || fail "the checkpoint has no $f"
done
[ -d "$work/c/checkpoint.previous" ] || fail "no earlier checkpoint kept"
damage() { # mode file
  rm -rf "$work/d" && cp -r "$work/c" "$work/d"
  local f="$work/d/checkpoint/$2"
  case $1 in
    flip) printf '\x5a\x5a\x5a\x5a\x5a\x5a\x5a\x5a' | dd of="$f" bs=1 seek=$(( $(stat -c %s "$f") / 2 )) conv=notrunc status=none ;;
    truncate) truncate -s $(( $(stat -c %s "$f") - 100 )) "$f" ;;
    remove) rm "$f" ;;
  esac
}
for case in "flip state.bin" "flip mesh_fixed.data" "truncate mesh_variable.data" "remove mesh_fixed.data" "flip mesh"; do
  read -r mode file <<<"$case"
  damage $mode $file
  sum=$(cat "$work/d"/checkpoint.previous/* | md5sum)
  "$exe" "$prm" "${small[@]}" "${ck[@]}" --restart "$work/d" > "$work/d.log" 2>&1
  expect 2 $? "checkpoint/$file" "$work/d.log" "restart with $mode $file"
  no_banner "$work/d.log" "restart with $mode $file"
  grep -q -- "--previous-checkpoint" "$work/d.log" || fail "$mode $file: the earlier checkpoint is not offered"
  [ "$(cat "$work/d"/checkpoint.previous/* | md5sum)" = "$sum" ] || fail "$mode $file: the earlier checkpoint was touched"
done
damage flip state.bin
"$exe" "$prm" "${small[@]}" "${ck[@]}" --restart "$work/d" --previous-checkpoint > "$work/d2.log" 2>&1 \
  || fail "--previous-checkpoint: $(tail -3 "$work/d2.log")"
cmp -s "$work/c/response.csv" "$work/d/response.csv" || fail "the run continued from the earlier checkpoint differs"
echo "2. flipped, truncated and missing checkpoint files refused (exit 2, the file named); the earlier checkpoint continues the run to the same response.csv"

# 3. a file-size limit during a run and from the start
long=("${coarse[@]}" --set "Biaxial test/Axial strain=-0.03" --set "Output/Checkpoint every steps=3")
if command -v prlimit > /dev/null; then
  "$exe" "$prm" "${long[@]}" --set "Output/Directory=$work/f" > "$work/f.log" 2>&1 &
  pid=$!
  pids+=($pid)
  wait_for "$work/f/checkpoint/manifest.txt" $pid || fail "no first checkpoint: $(tail -3 "$work/f.log")"
  kill -STOP $pid
  prlimit --pid $pid --fsize=100000
  kill -CONT $pid
  wait $pid
  status=$?
  expect 3 $status "File too large" "$work/f.log" "file-size limit during the run"
  grep -q "run stopped: cannot write" "$work/f.log" || fail "the stop does not name the write: $(tail -2 "$work/f.log")"
  ls "$work/f" "$work/f/checkpoint" | grep -q '\.tmp$' && fail "a .tmp file was left"
  [ -d "$work/f/checkpoint.new" ] && fail "the failed checkpoint was left"
  "$exe" "$prm" "${long[@]}" --restart "$work/f" > "$work/f2.log" 2>&1 \
    || fail "restart after the full disk: $(tail -3 "$work/f2.log")"
  "$exe" "$prm" "${long[@]}" --set "Output/Directory=$work/g" > "$work/g.log" 2>&1 \
    || fail "uninterrupted run: $(tail -3 "$work/g.log")"
  cmp -s "$work/f/response.csv" "$work/g/response.csv" || fail "the restarted run differs from the uninterrupted one"
  # MPI itself needs more than 100 kB for its session files: a limit from
  # the start is tried on cosserat-point, whose response.csv is 0.6 MB
  prlimit --fsize=100000 "$point" run "$source_dir/parameters/triaxial_compression.prm" \
    --set "Output/Directory=$work/h" --set "Output/Plot=false" > "$work/h.log" 2>&1
  expect 3 $? "run stopped: cannot write '$work/h/response.csv': File too large" "$work/h.log" \
    "cosserat-point under a file-size limit"
  ls "$work/h" | grep -q '\.tmp$' && fail "a .tmp file was left by cosserat-point"
  echo "3. a 100 kB file-size limit during the run: exit 3 naming the file, the last checkpoint restarts to the uninterrupted response.csv; cosserat-point: exit 3 naming response.csv"
else
  echo "3. skipped: no prlimit"
fi

# 4. one run per directory
"$exe" "$prm" "${long[@]}" --set "Output/Directory=$work/l" > "$work/l.log" 2>&1 &
pid=$!
pids+=($pid)
wait_for "$work/l/checkpoint/manifest.txt" $pid || fail "no checkpoint of the run to lock: $(tail -3 "$work/l.log")"
kill -STOP $pid
grep -q "pid: $pid" "$work/l/run.lock" || fail "run.lock does not name pid $pid: $(cat "$work/l/run.lock")"
for how in "--overwrite" "--restart $work/l" ""; do
  # shellcheck disable=SC2086
  "$exe" "$prm" "${long[@]}" --set "Output/Directory=$work/l" $how > "$work/l2.log" 2>&1
  expect 2 $? "in use by cosserat (pid $pid on host" "$work/l2.log" "second run ${how:-plain}"
done
kill -9 $pid
wait $pid 2> /dev/null
"$exe" "$prm" "${long[@]}" --restart "$work/l" > "$work/l3.log" 2>&1
expect 0 $? "stale lock .*pid $pid" "$work/l3.log" "restart after kill -9"
[ -e "$work/l/run.lock" ] && fail "the lock file stays after the run"
mkdir -p "$work/pt"
echo "program: cosserat-point" > "$work/pt/run.lock"
flock "$work/pt/run.lock" sleep 30 &
holder=$!
pids+=($holder)
sleep 0.3
"$point" run "$source_dir/parameters/triaxial_compression.prm" --set "Output/Directory=$work/pt" \
  --set "Output/Plot=false" > "$work/pt.log" 2>&1
expect 2 $? "in use by cosserat-point" "$work/pt.log" "cosserat-point into a held directory"
grep -q -- "--restart" "$work/pt.log" && fail "cosserat-point suggests --restart, which it does not have"
if [ -n "$dem" ]; then
  "$dem" "$source_dir/parameters/dem_biaxial.prm" --set "Output/Directory=$work/dem" --quiet > "$work/dem.log" 2>&1 &
  pid=$!
  pids+=($pid)
  wait_for "$work/dem/run_info.txt" $pid || fail "the DEM run did not start: $(tail -3 "$work/dem.log")"
  kill -STOP $pid
  "$dem" "$source_dir/parameters/dem_biaxial.prm" --set "Output/Directory=$work/dem" --overwrite \
    > "$work/dem2.log" 2>&1
  expect 2 $? "in use by cosserat-dem (pid $pid" "$work/dem2.log" "second DEM run"
  kill -9 $pid
fi
echo "4. a live run's directory refused to a second run, --overwrite and --restart (holder named); a stale lock reported and taken over${dem:+; cosserat-dem}; cosserat-point"

[ "$failures" -eq 0 ] && echo "cosserat_faults: all checks passed"
exit $((failures > 0))

#!/usr/bin/env bash
# The outputs as a real client reads them: ParaView's pvbatch opens the
# solution.pvd of a small 2-rank run (arrays, time steps, times) and renders
# omega to a PNG, the solution.pvd of a run killed by SIGKILL (only complete
# pieces named), and the particle and contact .pvd files of a small DEM run
# (tests/regression/paraview_check.py). pvbatch of Debian's paraview renders
# through X: without a display the script starts its own Xvfb. Exit 77 (skipped)
# when ParaView is not installed (scripts/install_dependencies.sh installs it).
# Usage: paraview_outputs.sh COSSERAT SOURCE_DIR [COSSERAT-DEM]
set -u
exe="$1"
source_dir="$2"
dem="${3:-}"
command -v pvbatch > /dev/null || { echo "SKIP: no pvbatch (apt-get install paraview python3-paraview)"; exit 77; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
work=$(mktemp -d)
pid=""
xvfb=""
trap '[ -n "$pid" ] && kill -9 $pid 2> /dev/null; [ -n "$xvfb" ] && kill $xvfb 2> /dev/null; rm -rf "$work"' EXIT
check=(pvbatch "$source_dir/tests/regression/paraview_check.py")
if [ -z "${DISPLAY:-}" ]; then
  # One X server for all three checks, started here: run by ctest, pvbatch
  # under xvfb-run aborted with "bad X server connection" (while the same
  # command from a shell worked). Xvfb writes the display number it chose to
  # -displayfd once it accepts connections.
  command -v Xvfb > /dev/null || { echo "FAIL: no display and no Xvfb (apt-get install xvfb)"; exit 1; }
  Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3> "$work/display" 2> "$work/xvfb.log" &
  xvfb=$!
  for _ in $(seq 1 200); do
    [ -s "$work/display" ] && break
    kill -0 $xvfb 2> /dev/null || break
    sleep 0.05
  done
  [ -s "$work/display" ] || { echo "FAIL: Xvfb did not start: $(tail -3 "$work/xvfb.log")"; exit 1; }
  export DISPLAY=":$(head -1 "$work/display")"
fi
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
prm="$source_dir/parameters/biaxial.prm"
small=(--set "Biaxial test/Mesh size=2.5" --set "Output/Plot=false" --set "Postprocess/fields/Every=1" --quiet)

# a small run on 2 ranks
mpirun -np 2 "$exe" "$prm" "${small[@]}" --set "Biaxial test/Axial strain=-0.006" \
  --set "Output/Directory=$work/fe" > "$work/fe.log" 2>&1 || fail "2-rank run: $(tail -3 "$work/fe.log")"
"${check[@]}" fe "$work/fe" > "$work/check_fe.log" 2>&1 \
  || fail "ParaView on the 2-rank run: $(grep -v '^ *[0-9]* *0x' "$work/check_fe.log" | tail -5)"
# the picture of omega: in a full ctest run pvbatch has been refused by the
# X server now and then ("bad X server connection", cause not found); that
# alone is reported, not failed, after three attempts; any other error fails
for attempt in 1 2 3; do
  "${check[@]}" fe "$work/fe" --png "$work/fe/omega_paraview.png" > "$work/check_png.log" 2>&1 && break
  if ! grep -q "bad X server connection" "$work/check_png.log"; then
    fail "ParaView's picture of the 2-rank run: $(grep -v '^ *[0-9]* *0x' "$work/check_png.log" | tail -5)"
    break
  fi
  [ "$attempt" -eq 3 ] && echo "note: no picture of omega: the X server refused pvbatch three times"
  sleep 1
done
grep "^omega" "$work/check_png.log"
grep "^solution" "$work/check_fe.log"

# a run killed with SIGKILL while it writes fields every step
"$exe" "$prm" "${small[@]}" --set "Biaxial test/Axial strain=-0.05" \
  --set "Output/Directory=$work/killed" > "$work/killed.log" 2>&1 &
pid=$!
for _ in $(seq 1 2400); do
  [ -f "$work/killed/solution.pvd" ] && [ "$(grep -c '<DataSet' "$work/killed/solution.pvd")" -ge 4 ] && break
  kill -0 $pid 2> /dev/null || break
  sleep 0.05
done
kill -9 $pid 2> /dev/null || fail "the run ended before it was killed: $(tail -2 "$work/killed.log")"
wait $pid 2> /dev/null
pid=""
"${check[@]}" fe "$work/killed" --killed > "$work/check_killed.log" 2>&1 \
  || fail "ParaView on the killed run: $(grep -v '^ *[0-9]* *0x' "$work/check_killed.log" | tail -5)"
grep "^solution" "$work/check_killed.log" | sed 's/^/killed run: /'

# a small DEM biaxial test
if [ -n "$dem" ]; then
  "$dem" "$source_dir/parameters/dem_biaxial.prm" --set "Sample/Number of particles=300" \
    --set "Loading/Final strain=0.01" --set "Output/Directory=$work/dem" --quiet \
    > "$work/dem.log" 2>&1 || fail "DEM run: $(tail -3 "$work/dem.log")"
  "${check[@]}" dem "$work/dem" > "$work/check_dem.log" 2>&1 \
    || fail "ParaView on the DEM run: $(grep -v '^ *[0-9]* *0x' "$work/check_dem.log" | tail -5)"
  grep -E "^(particles|contacts)" "$work/check_dem.log"
fi
[ "$failures" -eq 0 ] && echo "paraview_outputs: ParaView reads every output"
exit $((failures > 0))

#!/usr/bin/env bash
# The DEM sample's own pore-ratio map as the FE initial state (seed §6.3,
# Table 6.3), end to end:
#   1. a 2D DEM biaxial test (parameters/dem_biaxial.prm, fewer disks); it
#      writes pore_ratio_map.csv (the prepared sample, x,y,e in mm) and
#      rotation_map_NNNN.csv (mean particle rotation on the same grid) at its
#      snapshots;
#   2. the FE biaxial test of a specimen of the sample's size, no soft zone,
#      law (b) with the Table 6.2 quantities (E/sigma_c = 200, phi = 20,
#      psi = 10, nu = 0.2) and the map read as `Void ratio field` (bilinear);
#   3. one PNG: the DEM rotation map next to the FE omega field at the same
#      axial strains (the DEM snapshots), plus the initial pore-ratio map.
#
#   scripts/dem_fe_void_ratio.sh [BUILD_DIR] [OUTPUT_DIR]
# Environment: PARTICLES (default 600), STRAIN (final axial strain, 0.06),
# MESH_SIZE (FE cell size in mm; default: the mean grain diameter),
# INTERNAL_LENGTH (l in mm; default: the mean grain diameter -- the seed's
# 0.05 mm would need cells of 0.025 mm, about 3 million for this sample).
# e_min and e_c of law (b) are not in the seed for this case: the script
# takes 0.9 x the smallest and 1.1 x the largest value of the map.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=${2:-$root/results/dem_fe_void_ratio}
particles=${PARTICLES:-600}
strain=${STRAIN:-0.06}
dem="$build/dem/cosserat-dem"
fe="$build/apps/cosserat"
for exe in "$dem" "$fe"; do
  [ -x "$exe" ] || { echo "dem_fe_void_ratio: $exe not built" >&2; exit 2; }
done
mkdir -p "$out"
out=$(cd "$out" && pwd)

# 1. DEM, one thread, fewer disks, snapshots every 1 % of axial strain
sed -e "s|^set Threads .*|set Threads   = 1|" \
    -e "s|set Number of particles = .*|set Number of particles = $particles|" \
    -e "s|set Final strain .*|set Final strain            = $strain|" \
    -e "s|set Directory .*|set Directory                = $out/dem|" \
    -e "s|set Snapshot strain interval .*|set Snapshot strain interval = 0.01|" \
    -e "s|set Averaging study .*|set Averaging study          = false|" \
    "$root/parameters/dem_biaxial.prm" > "$out/dem_biaxial.prm"
echo "== DEM 2D biaxial, $particles disks, to axial strain $strain"
# --overwrite: a rerun replaces the DEM results of the previous one
"$dem" "$out/dem_biaxial.prm" --overwrite > "$out/dem.log" 2>&1 || { tail -5 "$out/dem.log" >&2; exit 3; }
map="$out/dem/pore_ratio_map.csv"
[ -s "$map" ] || { echo "dem_fe_void_ratio: the DEM run wrote no $map" >&2; exit 3; }

# 2. FE specimen of the map's extent (the grid includes the corners)
read -r width height emin emax < <(awk -F, 'NR > 1 && $1 !~ /^#/ {
    if ($1 > w) w = $1; if ($2 > h) h = $2
    if (n++ == 0 || $3 < lo) lo = $3; if ($3 > hi) hi = $3 }
  END { printf "%.6g %.6g %.6g %.6g\n", w, h, lo, hi }' "$map")
d50=$(awk -F, '/^#/ || $1 !~ /^[-0-9.]/ { next } { d += 2 * $3; n++ } END { printf "%.4g", 1e3 * d / n }' \
  "$out/dem/particles_final.csv")
mesh=$(awk -v h="${MESH_SIZE:-$d50}" 'BEGIN { printf "%.2f", h }')
l=${INTERNAL_LENGTH:-$d50}
width=$(awk -v w="$width" -v h="$mesh" 'BEGIN { printf "%.2f", h * int(w / h + 0.5) }')
height=$(awk -v w="$height" -v h="$mesh" 'BEGIN { printf "%.2f", h * int(w / h + 0.5) }')
e_min=$(awk -v e="$emin" 'BEGIN { printf "%.4f", 0.9 * e }')
e_c=$(awk -v e="$emax" 'BEGIN { printf "%.4f", 1.1 * e }')
pressure=$(awk -F, '!/^#/ && !/^stage/ && $8 != "" { print -$8; exit }' "$out/dem/dem_biaxial.csv")
echo "== FE biaxial: $width x $height mm, mesh $mesh mm, l = $l mm, sigma_c = $pressure kPa," \
     "map e in [$emin, $emax], e_min = $e_min, e_c = $e_c"
sets=(--set "Biaxial test/Width=$width" --set "Biaxial test/Height=$height"
      --set "Biaxial test/Mesh size=$mesh" --set "Biaxial test/Soft zone size=0"
      --set "Biaxial test/Confining pressure=$pressure" --set "Biaxial test/Axial strain=-$strain"
      --set "Void ratio field/Type=file" --set "Void ratio field/File=$map"
      --set "Output/Directory=$out/fe" --set "Postprocess/fields/Every=1")
for m in "Material normal" "Material soft"; do
  s="$m/Micropolar hypoplastic void ratio"
  sets+=(--set "$m/Law=micropolar hypoplastic void ratio" --set "$m/Internal length=$l"
         --set "$s/Stiffness ratio=200" --set "$s/Friction angle=20"
         --set "$s/Dilatancy angle=10" --set "$s/Initial Poisson ratio=0.2"
         --set "$s/Minimum void ratio=$e_min" --set "$s/Critical void ratio=$e_c")
done
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
  "$fe" "$root/parameters/biaxial.prm" "${sets[@]}" --overwrite > "$out/fe.log" 2>&1 || {
  echo "dem_fe_void_ratio: the FE run stopped early (see $out/fe.log); plotting what it reached"; }
grep "^cosserat:" "$out/fe.log" | tail -2

# 3. the PNG
/usr/bin/python3 "$root/scripts/plot_dem_fe_maps.py" "$out/dem" "$out/fe" --strain "$strain" \
  --output "$out/dem_fe_void_ratio.png"
echo "== wrote $out/dem_fe_void_ratio.png"

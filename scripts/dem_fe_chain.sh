#!/usr/bin/env bash
# The DEM -> FE chain in plane strain, end to end, with small sizes on one
# core:
#   1. a 2D DEM biaxial test (parameters/dem_biaxial.prm, fewer disks);
#   2. the link: Table 3.1 quantities, the plane-strain calibration of
#      C1..C4, the admissibility report and calibrated_material.prm;
#   3. the FE biaxial test (parameters/biaxial.prm) of a specimen of the DEM
#      specimen's size, confining pressure and internal length l = mean grain
#      diameter (as §6.3), with the calibrated quantities in both materials
#      (the soft zone 2 degrees weaker, the imperfection that starts the band);
#   4. one PNG: stress ratio and volumetric strain of DEM, FE and the material
#      point on the same axes, and the DEM rotation-rate field next to the FE
#      one at the end of loading.
#
#   scripts/dem_fe_chain.sh [BUILD_DIR] [OUTPUT_DIR]
# Environment: PARTICLES (default 600), STRAIN (final axial strain, 0.08),
# MESH_SIZE (FE cell size in mm, default: the mean grain diameter).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=${2:-$root/results/dem_fe_chain}
particles=${PARTICLES:-600}
strain=${STRAIN:-0.08}
dem="$build/dem/cosserat-dem"
fe="$build/apps/cosserat"
for exe in "$dem" "$fe"; do
  [ -x "$exe" ] || { echo "dem_fe_chain: $exe not built" >&2; exit 2; }
done
command -v gnuplot > /dev/null || { echo "dem_fe_chain: gnuplot is needed for the PNG" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)

# 1. DEM, one thread, fewer disks
sed -e "s|^set Threads .*|set Threads   = 1|" \
    -e "s|set Number of particles = .*|set Number of particles = $particles|" \
    -e "s|set Final strain .*|set Final strain            = $strain|" \
    -e "s|set Directory .*|set Directory                = $out/dem|" \
    -e "s|set Averaging study .*|set Averaging study          = false|" \
    "$root/parameters/dem_biaxial.prm" > "$out/dem_biaxial.prm"
echo "== DEM 2D biaxial, $particles disks"
# --overwrite: a rerun replaces the DEM results of the previous one
"$dem" "$out/dem_biaxial.prm" --overwrite > "$out/dem.log"
grep -E "^(particles|wall time):" "$out/dem/summary.txt"

# 2. the link (plane strain: the DEM biaxial test is a plane-strain test)
echo "== calibration"
"$dem" calibrate "$out/dem/dem_biaxial.csv" "$out/calibration" --overwrite | tee "$out/calibration.log"

# 3. FE specimen of the DEM's size: initial box from the final particles and
#    the final wall strains; l = mean grain diameter [mm]
read -r width height d50 < <(awk -F, -v ea="$(tail -1 "$out/dem/dem_biaxial.csv" | cut -d, -f4)" \
  -v el="$(tail -1 "$out/dem/dem_biaxial.csv" | cut -d, -f5)" '
  /^#/ || $1 !~ /^[-0-9.]/ { next }
  { x = $1; y = $2; r = $3; n++; d += 2 * r
    if (n == 1 || x - r < x0) x0 = x - r; if (n == 1 || x + r > x1) x1 = x + r
    if (n == 1 || y - r < y0) y0 = y - r; if (n == 1 || y + r > y1) y1 = y + r }
  END { printf "%.6g %.6g %.6g\n", 1e3 * (x1 - x0) / (1 + el), 1e3 * (y1 - y0) / (1 + ea), 1e3 * d / n }' \
  "$out/dem/particles_final.csv")
# the FE mesh needs width and height that are multiples of the cell size:
# round the cell to 0.01 mm and the specimen to whole cells (within h/2)
mesh=$(awk -v h="${MESH_SIZE:-$d50}" 'BEGIN { printf "%.2f", h }')
width=$(awk -v w="$width" -v h="$mesh" 'BEGIN { n = 2 * int(w / h / 2 + 0.5); printf "%.2f", n * h }')  # even: the middle bottom node is fixed
height=$(awk -v w="$height" -v h="$mesh" 'BEGIN { n = int(w / h + 0.5); printf "%.2f", n * h }')
pressure=$(awk -F, '!/^#/ && !/^stage/ { print -$8; exit }' "$out/dem/dem_biaxial.csv")
sect="$out/calibration/calibrated_material.prm"
value() { grep "set $1 " "$sect" | head -1 | sed 's/.*= *//; s/ *#.*//'; }
given=$(value "Constants given as")
E=$(value "Stiffness ratio"); phi=$(value "Friction angle")
psi=$(value "Dilatancy angle"); nu=$(value "Initial Poisson ratio")
phi_soft=$(awk -v p="$phi" 'BEGIN { print p - 2 }')
echo "== FE biaxial: $width x $height mm, mesh $mesh mm, l = $d50 mm, sigma_c = $pressure kPa"
sets=(--set "Biaxial test/Width=$width" --set "Biaxial test/Height=$height"
      --set "Biaxial test/Mesh size=$mesh" --set "Biaxial test/Soft zone size=$(awk -v w="$width" -v h="$mesh" 'BEGIN { printf "%.2f", h * int(w / 4 / h + 0.5) }')"
      --set "Biaxial test/Soft zone y=$(awk -v H="$height" -v h="$mesh" 'BEGIN { printf "%.2f", h * int(H / 10 / h + 0.5) }')"
      --set "Biaxial test/Confining pressure=$pressure" --set "Biaxial test/Axial strain=-$strain"
      --set "Output/Directory=$out/fe" --set "Postprocess/fields/Every=1")
for m in "Material normal" "Material soft"; do
  f=$phi; [ "$m" = "Material soft" ] && f=$phi_soft
  sets+=(--set "$m/Internal length=$d50"
         --set "$m/Micropolar hypoplastic/Constants given as=$given"
         --set "$m/Micropolar hypoplastic/Stiffness ratio=$E"
         --set "$m/Micropolar hypoplastic/Friction angle=$f"
         --set "$m/Micropolar hypoplastic/Dilatancy angle=$psi"
         --set "$m/Micropolar hypoplastic/Initial Poisson ratio=$nu")
done
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
  "$fe" "$root/parameters/biaxial.prm" "${sets[@]}" --overwrite > "$out/fe.log" 2>&1 || {
  echo "dem_fe_chain: the FE run stopped early (see $out/fe.log); plotting what it reached"; }
tail -3 "$out/fe.log"

# 4. fields: DEM averaged angular velocity per unit axial strain rate
#    (grid_averages.csv, end of loading) and the FE d(omega)/d|eps1| between
#    its last two outputs, both in rad per unit axial strain
rate=$(grep "set Strain rate" "$out/dem_biaxial.prm" | sed 's/.*= *//; s/ *#.*//')
awk -F, -v r="$rate" 'NR == 1 || /^#/ { next } $1 == "x" { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { print 1e3 * $c["x"], 1e3 * $c["y"], $c["rotation_z"] / r }' "$out/dem/grid_averages.csv" > "$out/dem_rotation.dat"
/usr/bin/python3 - "$out/fe" "$strain" > "$out/fe_rotation.dat" <<'EOF'
# d(omega)/d|eps1| at the nodes between the last two outputs of solution.pvd
# (deal.II VTU, base64 + zlib, one piece per rank); standard library only.
import base64, os, struct, sys, zlib
import xml.etree.ElementTree as ET
d, eps = sys.argv[1], float(sys.argv[2])
recs = [(float(e.get("timestep")), e.get("file")) for e in ET.parse(os.path.join(d, "solution.pvd")).iter("DataSet")]
def arrays(path):
    root = ET.parse(path).getroot()
    if root.get("type") == "PUnstructuredGrid":
        out = {}
        for p in root.iter("Piece"):
            for k, v in arrays(os.path.join(os.path.dirname(path), p.get("Source"))).items():
                out.setdefault(k, []).extend(v)
        return out
    comp = root.get("compressor") is not None
    out = {}
    for a in root.iter("DataArray"):
        name = a.get("Name") or "points"
        raw = "".join(a.text.split())
        fmt, size = {"Float32": ("f", 4), "Float64": ("d", 8), "Int32": ("i", 4), "UInt8": ("B", 1)}[a.get("type")]
        if comp:
            head = base64.b64decode(raw[:24])
            nb = struct.unpack("<I", head[:4])[0]
            hlen = 4 * (3 + nb)
            hlen64 = ((hlen + 2) // 3) * 4
            sizes = struct.unpack("<%dI" % (3 + nb), base64.b64decode(raw[:hlen64])[:hlen])[3:]
            body = base64.b64decode(raw[hlen64:])
            data, pos = b"", 0
            for s in sizes:
                data += zlib.decompress(body[pos:pos + s]); pos += s
        else:
            data = base64.b64decode(raw)[4:]
        out[name] = list(struct.unpack("<%d%s" % (len(data) // size, fmt), data))
    return out
(l0, f0), (l1, f1) = recs[-2], recs[-1]
a0, a1 = arrays(os.path.join(d, f0)), arrays(os.path.join(d, f1))
pts = next(v for k, v in a1.items() if k.lower() in ("points", "coordinates"))
w0, w1 = a0["omega"], a1["omega"]
de = (l1 - l0) * eps
for i in range(len(w1)):
    print(pts[3 * i], pts[3 * i + 1], (w1[i] - w0[i]) / de)
EOF

# one PNG
fe_csv="$out/fe/response.csv"
col() { head -1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1; }
cat > "$out/chain.gp" <<EOF
set terminal pngcairo size 1500,1000 noenhanced font ',10'
set output '$out/dem_fe_chain.png'
set datafile separator ','
set multiplot layout 2,2 title 'DEM 2D biaxial ($particles disks) -> plane-strain calibration -> FE biaxial ($width x $height mm, l = $d50 mm)'
set grid
set xlabel 'axial strain -eps_1'
set ylabel 'stress ratio sigma_1/sigma_3'
set key bottom right
plot '$out/calibration/curve_for_calibration.csv' using (-\$1):(\$4/\$5) every ::1 with lines lw 2 title 'DEM', \
     '$fe_csv' using (-column($(col "$fe_csv" eps_axial))):(column($(col "$fe_csv" stress_ratio))) every ::1 with linespoints pt 7 ps 0.5 lw 2 title 'FE', \
     '$out/calibration/material_point_biaxial.csv' using (-\$1):6 every ::1 with lines dt 2 lw 2 title 'material point (plane strain)'
set ylabel 'volumetric strain eps_v (dilation positive)'
set key top left
plot '$out/calibration/curve_for_calibration.csv' using (-\$1):3 every ::1 with lines lw 2 title 'DEM', \
     '$fe_csv' using (-column($(col "$fe_csv" eps_axial))):(column($(col "$fe_csv" eps_vol))) every ::1 with linespoints pt 7 ps 0.5 lw 2 title 'FE', \
     '$out/calibration/material_point_biaxial.csv' using (-\$1):3 every ::1 with lines dt 2 lw 2 title 'material point (plane strain)'
set datafile separator whitespace
set size ratio -1
set xlabel 'x [mm]'; set ylabel 'y [mm]'
set palette defined (-1 'blue', 0 'white', 1 'red')
set key off
stats '$out/fe_rotation.dat' using 3 nooutput
m = (abs(STATS_min) > abs(STATS_max) ? abs(STATS_min) : abs(STATS_max))
stats '$out/dem_rotation.dat' using 3 nooutput
md = (abs(STATS_min) > abs(STATS_max) ? abs(STATS_min) : abs(STATS_max))
set cbrange [-md:md]
set title 'DEM: averaged particle rotation rate per unit axial strain [rad] at the end'
plot '$out/dem_rotation.dat' using 1:2:3 with points pt 5 ps 2.5 palette
set cbrange [-m:m]
set title 'FE: d omega / d|eps_1| [rad] between the last two outputs'
plot '$out/fe_rotation.dat' using 1:2:3 with points pt 7 ps 0.6 palette
unset multiplot
EOF
gnuplot "$out/chain.gp"
echo "== wrote $out/dem_fe_chain.png"

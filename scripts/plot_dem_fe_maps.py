#!/usr/bin/python3
"""Side by side: the DEM sample's maps (pore ratio, mean particle rotation on
a grid) and the FE fields (void_ratio, omega) at the same axial strains.

    /usr/bin/python3 scripts/plot_dem_fe_maps.py DEM_DIR FE_DIR --strain 0.06 --output maps.png

DEM_DIR holds pore_ratio_map.csv, rotation_map_NNNN.csv, particles.pvd and
dem_biaxial.csv of a cosserat-dem biaxial run; FE_DIR a cosserat result
(solution.pvd, whose time axis is the load factor) loaded to axial strain
--strain. The DEM snapshots' strains come from their times in particles.pvd
and the time and eps_axial columns of dem_biaxial.csv; the rotation maps are
the loading snapshots, the last ones of particles.pvd. For each of up to
--columns DEM snapshots the FE output with the nearest axial strain is drawn.
"""
import argparse
import csv
import glob
import os
import sys
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu_io  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402


def fail(message):
    sys.exit("plot_dem_fe_maps: " + message)


def read_grid(path, column):
    with open(path) as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    if not rows or column not in rows[0]:
        fail("%s has no column '%s'" % (path, column))
    x = np.array([float(r["x"]) for r in rows])
    y = np.array([float(r["y"]) for r in rows])
    v = np.array([float(r[column]) for r in rows])
    xs, ys = np.unique(x), np.unique(y)
    if len(xs) * len(ys) != len(rows):
        fail("%s is not a complete grid" % path)
    grid = np.full((len(ys), len(xs)), np.nan)
    grid[np.searchsorted(ys, y), np.searchsorted(xs, x)] = v
    return xs, ys, grid


def dem_snapshot_strains(dem_dir, n_maps):
    """|axial strain| of the last n_maps snapshots of particles.pvd."""
    pvd = os.path.join(dem_dir, "particles.pvd")
    times = [float(d.get("timestep")) for d in ET.parse(pvd).getroot().iter("DataSet")]
    if len(times) < n_maps:
        fail("%s lists %d snapshots for %d rotation maps" % (pvd, len(times), n_maps))
    times = times[len(times) - n_maps:]
    t, e = [], []
    with open(os.path.join(dem_dir, "dem_biaxial.csv")) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        for r in rows:
            if r.get("stage") == "axial":
                t.append(float(r["time_s"]))
                e.append(abs(float(r["eps_axial"])))
    if not t:
        fail("no loading rows in dem_biaxial.csv")
    return [float(np.interp(tt, t, e)) for tt in times]


def fe_steps(fe_dir):
    pvd = os.path.join(fe_dir, "solution.pvd")
    if not os.path.isfile(pvd):
        fail("no %s" % pvd)
    return [float(d.get("timestep")) for d in ET.parse(pvd).getroot().iter("DataSet")]


def draw_fe(ax, fe_dir, step, field, cmap, limits):
    mesh = vtu_io.read_result(os.path.join(fe_dir, "solution.pvd"), step)
    if field not in mesh.fields:
        fail("%s has no field %s" % (fe_dir, field))
    values = np.asarray(mesh.fields[field])
    polys, colors = [], []
    for cell in mesh.cells:
        ids = list(cell)  # vtu_io gives the cells in outline order
        polys.append(mesh.points[ids][:, :2])
        colors.append(values[list(cell)].mean())
    pc = PolyCollection(polys, array=np.array(colors), cmap=cmap, edgecolors="none")
    if limits:
        pc.set_clim(*limits)
    ax.add_collection(pc)
    ax.autoscale_view()
    ax.set_aspect("equal")
    return pc


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dem_dir")
    parser.add_argument("fe_dir")
    parser.add_argument("--strain", type=float, required=True,
                        help="|axial strain| of the FE run at load factor 1")
    parser.add_argument("--columns", type=int, default=3, help="snapshots drawn (default 3)")
    parser.add_argument("--output", default="dem_fe_maps.png")
    args = parser.parse_args()
    try:
        maps = sorted(glob.glob(os.path.join(args.dem_dir, "rotation_map_*.csv")))
        if not maps:
            fail("no rotation_map_*.csv in %s" % args.dem_dir)
        strains = dem_snapshot_strains(args.dem_dir, len(maps))
        lambdas = fe_steps(args.fe_dir)
        fe_strains = [lam * args.strain for lam in lambdas]
        # the DEM snapshots, spread over the loading, that the FE run reached
        reach = max(fe_strains)
        usable = [k for k, s in enumerate(strains) if 0 < s <= reach * 1.02]
        if not usable:
            fail("the FE run reached |eps1| = %.4g, before the first DEM snapshot" % reach)
        picks = sorted(set(usable[int(round(i * (len(usable) - 1) / max(1, args.columns - 1)))]
                           for i in range(min(args.columns, len(usable)))))
        n = len(picks) + 1
        fig, axes = plt.subplots(2, n, figsize=(3.4 * n, 7.5), squeeze=False)
        xs, ys, e = read_grid(os.path.join(args.dem_dir, "pore_ratio_map.csv"), "e")
        a = axes[0][0]
        m = a.pcolormesh(xs, ys, e, shading="nearest", cmap="viridis")
        a.set_aspect("equal")
        a.set_title("DEM pore ratio (prepared)", fontsize=9)
        fig.colorbar(m, ax=a, shrink=0.7)
        pc = draw_fe(axes[1][0], args.fe_dir, 0, "void_ratio", "viridis", (np.nanmin(e), np.nanmax(e)))
        axes[1][0].set_title("FE initial void_ratio", fontsize=9)
        fig.colorbar(pc, ax=axes[1][0], shrink=0.7)
        for c, k in enumerate(picks, 1):
            xs, ys, rot = read_grid(maps[k], "rotation")
            lim = np.nanmax(np.abs(rot)) or 1.0
            a = axes[0][c]
            m = a.pcolormesh(xs, ys, rot, shading="nearest", cmap="coolwarm", vmin=-lim, vmax=lim)
            a.set_aspect("equal")
            a.set_title("DEM rotation, |eps1| = %.2f %%" % (100 * strains[k]), fontsize=9)
            fig.colorbar(m, ax=a, shrink=0.7)
            j = int(np.argmin([abs(s - strains[k]) for s in fe_strains]))
            mesh_omega = vtu_io.read_result(os.path.join(args.fe_dir, "solution.pvd"), j)
            flim = float(np.max(np.abs(mesh_omega.fields["omega"]))) or 1.0
            pc = draw_fe(axes[1][c], args.fe_dir, j, "omega", "coolwarm", (-flim, flim))
            axes[1][c].set_title("FE omega, |eps1| = %.2f %%" % (100 * fe_strains[j]), fontsize=9)
            fig.colorbar(pc, ax=axes[1][c], shrink=0.7)
        for row in axes:
            for a in row:
                a.set_xlabel("x [mm]", fontsize=8)
                a.set_ylabel("y [mm]", fontsize=8)
                a.tick_params(labelsize=7)
        fig.suptitle("DEM sample -> pore-ratio map -> FE biaxial (rotations in rad, counter-clockwise positive)",
                     fontsize=10)
        fig.tight_layout()
        fig.savefig(args.output, dpi=110)
    except vtu_io.InputError as e:
        fail(str(e))
    except OSError as e:
        fail(str(e))
    print("plot_dem_fe_maps: wrote", args.output)


if __name__ == "__main__":
    main()

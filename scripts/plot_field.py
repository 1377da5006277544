#!/usr/bin/python3
"""Plot one field of a cosserat result (.pvd, .pvtu or .vtu) to a PNG.

    /usr/bin/python3 scripts/plot_field.py results/biaxial/solution.pvd --field omega
    /usr/bin/python3 scripts/plot_field.py results/biaxial/solution.pvd --field T22 --step 10

Point fields (omega, displacement) are drawn per node, cell fields (T11, ...,
void_ratio, continuum_rotation, relative_rotation, mpi_rank) per cell.
Needs python3-matplotlib (Debian); ParaView opens the same files directly.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu_io  # noqa: E402


def read_polys(path, step, field):
    """Cell outlines and one colour per cell (the mean of the cell's vertex values)."""
    try:
        mesh = vtu_io.read_result(path, step)
        values = mesh.field(field)
    except vtu_io.InputError as e:
        sys.exit("plot_field: %s" % e)
    if values.ndim > 1:
        values = values[:, 0]
    return mesh.points[mesh.cells][:, :, :2], values[mesh.cells].mean(axis=1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result", help=".pvd, .pvtu or .vtu file")
    parser.add_argument("--field", default="omega")
    parser.add_argument("--step", type=int, default=-1, help="index in the .pvd (default: last)")
    parser.add_argument("-o", "--output", help="PNG file (default: <field>.png next to the result)")
    args = parser.parse_args()
    polys, colors = read_polys(args.result, args.step, args.field)
    fig, ax = plt.subplots(figsize=(4, 9))
    coll = PolyCollection(polys, array=colors, cmap="viridis", edgecolors="none")
    ax.add_collection(coll)
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(args.field)
    fig.colorbar(coll, ax=ax, shrink=0.8)
    out = args.output or os.path.join(os.path.dirname(os.path.abspath(args.result)), args.field + ".png")
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print("plot_field: wrote", out)


if __name__ == "__main__":
    main()

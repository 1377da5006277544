#!/usr/bin/python3
"""Plot one field of a cosserat result (.pvd, .pvtu or .vtu) to a PNG.

    /usr/bin/python3 scripts/plot_field.py results/biaxial/solution.pvd --field omega
    /usr/bin/python3 scripts/plot_field.py results/biaxial/solution.pvd --field T22 --step 10

Point fields (omega, displacement) are drawn per node, cell fields (T11, ...,
void_ratio, continuum_rotation, relative_rotation, mpi_rank) per cell.
Needs python3-matplotlib (Debian); ParaView opens the same files directly.
"""
import argparse
import base64
import os
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

TYPES = {"Float32": ("f", 4), "Float64": ("d", 8), "Int32": ("i", 4), "UInt8": ("B", 1)}


def decode(array, compressed):
    """Values of a binary DataArray written by deal.II (zlib + base64)."""
    fmt, size = TYPES[array.get("type")]
    text = "".join(array.text.split())
    if compressed:
        header = base64.b64decode(text[:24])
        nblocks = struct.unpack("<I", header[:4])[0]
        header_len = 4 * (3 + nblocks)
        header_chars = 4 * ((header_len + 2) // 3)
        header = base64.b64decode(text[:header_chars])
        sizes = struct.unpack("<%dI" % (3 + nblocks), header)[3:]
        raw = base64.b64decode(text[header_chars:])
        data, pos = b"", 0
        for s in sizes:
            data += zlib.decompress(raw[pos:pos + s])
            pos += s
    else:
        raw = base64.b64decode(text)
        data = raw[4:]
    return struct.unpack("<%d%s" % (len(data) // size, fmt), data)


def read_piece(path, field):
    root = ET.parse(path).getroot()
    compressed = root.get("compressor") is not None
    piece = root.find("UnstructuredGrid/Piece")
    points = decode(piece.find("Points/DataArray"), compressed)
    conn = decode(piece.find("Cells/DataArray[@Name='connectivity']"), compressed)
    offsets = decode(piece.find("Cells/DataArray[@Name='offsets']"), compressed)
    where, values, ncomp = None, None, 1
    for kind in ("PointData", "CellData"):
        for a in piece.findall(kind + "/DataArray"):
            if a.get("Name") == field:
                where, values = kind, decode(a, compressed)
                ncomp = int(a.get("NumberOfComponents", "1"))
    if values is None:
        names = [a.get("Name") for k in ("PointData", "CellData") for a in piece.findall(k + "/DataArray")]
        sys.exit("plot_field: no field '%s' in %s; available: %s" % (field, path, ", ".join(names)))
    polys, colors, start = [], [], 0
    for c, end in enumerate(offsets):
        ids = conn[start:end]
        start = end
        # deal.II's quads: 0 1 3 2 order gives the outline 0 1 2 3
        polys.append([(points[3 * i], points[3 * i + 1]) for i in ids])
        if where == "CellData":
            colors.append(values[c * ncomp])
        else:
            colors.append(sum(values[ncomp * i] for i in ids) / len(ids))
    return polys, colors


def pieces_of(path, step):
    if path.endswith(".pvd"):
        root = ET.parse(path).getroot()
        files = [d.get("file") for d in root.iter("DataSet")]
        path = os.path.join(os.path.dirname(path), files[step])
    if path.endswith(".pvtu"):
        root = ET.parse(path).getroot()
        return [os.path.join(os.path.dirname(path), p.get("Source")) for p in root.iter("Piece")]
    return [path]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result", help=".pvd, .pvtu or .vtu file")
    parser.add_argument("--field", default="omega")
    parser.add_argument("--step", type=int, default=-1, help="index in the .pvd (default: last)")
    parser.add_argument("-o", "--output", help="PNG file (default: <field>.png next to the result)")
    args = parser.parse_args()
    polys, colors = [], []
    for piece in pieces_of(args.result, args.step):
        p, c = read_piece(piece, args.field)
        polys += p
        colors += c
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

"""Read and write the VTK XML files of a cosserat result (.pvd, .pvtu, .vtu).

deal.II's DataOut writes every cell with its own vertices (a node shared by
four cells appears four times) and every field, the cell averages included,
as point data on those vertices: a cell field has the same value on the four
vertices of a cell. DataArrays are "binary" (base64), optionally zlib
compressed (compressor="vtkZLibDataCompressor", UInt32 block headers);
"ascii" arrays are read too.

    import vtu_io
    mesh = vtu_io.read_result("results/biaxial/solution.pvd", step=-1)
    mesh.points      # (n, 3) float
    mesh.cells       # (m, 4) int, the outline order of VTK quads
    mesh.fields      # name -> (n,) or (n, k) array on the points
    mesh.cell_value("T22")   # (m,) value of a cell field (mean over the cell)

write_vtu() writes the same format (used by the tests).
"""
import base64
import os
import struct
import xml.etree.ElementTree as ET
import zlib

import numpy as np

TYPES = {
    "Float32": np.dtype("<f4"),
    "Float64": np.dtype("<f8"),
    "Int32": np.dtype("<i4"),
    "Int64": np.dtype("<i8"),
    "UInt32": np.dtype("<u4"),
    "UInt64": np.dtype("<u8"),
    "UInt8": np.dtype("u1"),
}


class InputError(Exception):
    """A problem with the user's input (missing file, missing field, bad format)."""


def decode(array, compressed):
    """Values of one DataArray element as a flat numpy array."""
    kind = array.get("type")
    if kind not in TYPES:
        raise InputError("unsupported DataArray type '%s'" % kind)
    dtype = TYPES[kind]
    fmt = array.get("format", "ascii")
    text = array.text or ""
    if fmt == "ascii":
        return np.array(text.split(), dtype=dtype)
    if fmt != "binary":
        raise InputError("DataArray format '%s' (appended raw data) is not supported" % fmt)
    text = "".join(text.split())
    if compressed:
        first = base64.b64decode(text[:8])
        nblocks = struct.unpack("<I", first[:4])[0]
        header_len = 4 * (3 + nblocks)
        header_chars = 4 * ((header_len + 2) // 3)
        header = base64.b64decode(text[:header_chars])
        sizes = struct.unpack("<%dI" % (3 + nblocks), header[:header_len])[3:]
        raw = base64.b64decode(text[header_chars:])
        parts, pos = [], 0
        for s in sizes:
            parts.append(zlib.decompress(raw[pos:pos + s]))
            pos += s
        data = b"".join(parts)
    else:
        raw = base64.b64decode(text)
        nbytes = struct.unpack("<I", raw[:4])[0]
        data = raw[4:4 + nbytes]
    return np.frombuffer(data, dtype=dtype).copy()


class Mesh:
    """Points, quadrilateral (or other) cells and point fields of one result."""

    def __init__(self, points, cells, fields, source):
        self.points = points
        self.cells = cells
        self.fields = fields
        self.source = source

    def field(self, name):
        if name not in self.fields:
            raise InputError("no field '%s' in %s; available: %s"
                             % (name, self.source, ", ".join(sorted(self.fields))))
        return self.fields[name]

    def cell_value(self, name, component=0):
        values = self.field(name)
        if values.ndim > 1:
            values = values[:, component]
        return values[self.cells].mean(axis=1)

    def is_cell_field(self, name):
        """True if the field is constant on every cell (a cell average)."""
        values = self.field(name)
        if values.ndim > 1:
            values = values[:, 0]
        v = values[self.cells]
        scale = max(float(np.abs(values).max()), 1e-300)
        return bool(np.all(np.abs(v - v[:, :1]) <= 1e-6 * scale))


def read_vtu(path):
    """One .vtu piece."""
    if not os.path.isfile(path):
        raise InputError("file not found: %s" % path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise InputError("%s is not a readable XML file (%s)" % (path, e))
    if root.get("header_type", "UInt32") != "UInt32":
        raise InputError("%s: only UInt32 block headers are supported" % path)
    compressed = root.get("compressor") is not None
    piece = root.find("UnstructuredGrid/Piece")
    if piece is None:
        raise InputError("%s holds no UnstructuredGrid piece" % path)
    try:
        points = decode(piece.find("Points/DataArray"), compressed).astype(float).reshape(-1, 3)
        conn = decode(piece.find("Cells/DataArray[@Name='connectivity']"), compressed).astype(np.int64)
        offsets = decode(piece.find("Cells/DataArray[@Name='offsets']"), compressed).astype(np.int64)
        fields = {}
        ncells = len(offsets)
        for kind in ("PointData", "CellData"):
            for a in piece.findall(kind + "/DataArray"):
                v = decode(a, compressed).astype(float)
                ncomp = int(a.get("NumberOfComponents", "1"))
                if ncomp > 1:
                    v = v.reshape(-1, ncomp)
                fields[(kind, a.get("Name"))] = v
    except (AttributeError, ValueError, zlib.error, struct.error) as e:
        raise InputError("%s: cannot decode its data arrays (%s)" % (path, e))
    nv = np.diff(np.concatenate([[0], offsets]))
    if ncells == 0 or np.any(nv != nv[0]):
        raise InputError("%s: expected cells with one number of vertices" % path)
    cells = conn.reshape(ncells, nv[0])
    # cell data (not written by deal.II, but by other tools) becomes point
    # data on duplicated vertices, the layout deal.II uses
    out = {}
    if any(k == "CellData" for k, _ in fields):
        new_points = points[cells.ravel()]
        for (kind, name), v in fields.items():
            if kind == "PointData":
                out[name] = v[cells.ravel()]
            else:
                out[name] = np.repeat(v, nv[0], axis=0)
        points = new_points
        cells = np.arange(ncells * nv[0]).reshape(ncells, nv[0])
    else:
        out = {name: v for (_, name), v in fields.items()}
    return Mesh(points, cells, out, path)


def pieces_of(path, step=-1):
    """The .vtu files of a .pvd (at one step), .pvtu or .vtu, and the step's time."""
    if not os.path.exists(path):
        raise InputError("file not found: %s" % path)
    time = None
    if path.endswith(".pvd"):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise InputError("%s is not a readable XML file (%s)" % (path, e))
        sets = list(root.iter("DataSet"))
        if not sets:
            raise InputError("%s lists no data sets" % path)
        if not -len(sets) <= step < len(sets):
            raise InputError("%s has %d steps (0..%d); step %d does not exist"
                             % (path, len(sets), len(sets) - 1, step))
        time = sets[step].get("timestep")
        path = os.path.join(os.path.dirname(path), sets[step].get("file"))
        if not os.path.exists(path):
            raise InputError("file not found: %s (listed in the .pvd)" % path)
    if path.endswith(".pvtu"):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise InputError("%s is not a readable XML file (%s)" % (path, e))
        return [os.path.join(os.path.dirname(path), p.get("Source")) for p in root.iter("Piece")], time, path
    if path.endswith(".vtu"):
        return [path], time, path
    raise InputError("%s: expected a .pvd, .pvtu or .vtu file" % path)


def read_result(path, step=-1):
    """All pieces of a .pvd step, .pvtu or .vtu as one Mesh."""
    files, time, resolved = pieces_of(path, step)
    meshes = [read_vtu(f) for f in files]
    names = set(meshes[0].fields)
    for m in meshes[1:]:
        names &= set(m.fields)
    points, cells, fields, offset = [], [], {n: [] for n in names}, 0
    for m in meshes:
        points.append(m.points)
        cells.append(m.cells + offset)
        offset += len(m.points)
        for n in names:
            fields[n].append(m.fields[n])
    mesh = Mesh(np.concatenate(points), np.concatenate(cells),
                {n: np.concatenate(v) for n, v in fields.items()}, resolved)
    mesh.time = time
    return mesh


def _encode(values, dtype, compress):
    data = np.ascontiguousarray(values, dtype=dtype).tobytes()
    if not compress:
        return base64.b64encode(struct.pack("<I", len(data)) + data).decode()
    block = zlib.compress(data)
    header = struct.pack("<4I", 1, len(data), len(data), len(block))
    return base64.b64encode(header).decode() + base64.b64encode(block).decode()


def write_vtu(path, points, cells, point_data=None, cell_data=None, compress=True, ascii=False):
    """Write a .vtu of quadrilaterals (VTK type 9; cells in the 0 1 2 3 outline
    order) or triangles (type 5) with point and cell fields."""
    points = np.asarray(points, dtype=float)
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    cells = np.asarray(cells, dtype=np.int64)
    nv = cells.shape[1]
    vtk_type = {3: 5, 4: 9}[nv]

    def array(name, values, dtype, ncomp=1):
        attrs = ' type="%s"' % {np.dtype("<f8"): "Float64", np.dtype("<f4"): "Float32",
                                 np.dtype("<i4"): "Int32", np.dtype("u1"): "UInt8"}[np.dtype(dtype)]
        if name:
            attrs += ' Name="%s"' % name
        if ncomp > 1:
            attrs += ' NumberOfComponents="%d"' % ncomp
        if ascii:
            body = " ".join(repr(float(x)) if np.dtype(dtype).kind == "f" else str(int(x))
                            for x in np.ravel(values))
            return '<DataArray%s format="ascii">\n%s\n</DataArray>\n' % (attrs, body)
        return '<DataArray%s format="binary">\n%s\n</DataArray>\n' % (attrs, _encode(values, dtype, compress))

    out = ['<?xml version="1.0" ?>\n',
           '<VTKFile type="UnstructuredGrid" version="0.1"%s byte_order="LittleEndian">\n'
           % (' compressor="vtkZLibDataCompressor"' if compress and not ascii else ""),
           "<UnstructuredGrid>\n",
           '<Piece NumberOfPoints="%d" NumberOfCells="%d" >\n' % (len(points), len(cells)),
           "<Points>\n", array(None, points, "<f4", 3), "</Points>\n",
           "<Cells>\n",
           array("connectivity", cells, "<i4"),
           array("offsets", nv * np.arange(1, len(cells) + 1), "<i4"),
           array("types", np.full(len(cells), vtk_type), "u1"),
           "</Cells>\n"]
    for tag, data in (("PointData", point_data), ("CellData", cell_data)):
        if data:
            out.append("<%s>\n" % tag)
            for name, v in data.items():
                v = np.asarray(v, dtype=float)
                out.append(array(name, v, "<f4", v.shape[1] if v.ndim > 1 else 1))
            out.append("</%s>\n" % tag)
    out += ["</Piece>\n", "</UnstructuredGrid>\n", "</VTKFile>\n"]
    with open(path, "w") as f:
        f.write("".join(out))


def write_pvtu(path, pieces, point_names):
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="PUnstructuredGrid" version="0.1" '
                'byte_order="LittleEndian">\n  <PUnstructuredGrid GhostLevel="0">\n    <PPointData>\n')
        for n in point_names:
            f.write('    <PDataArray type="Float32" Name="%s" format="ascii"/>\n' % n)
        f.write('    </PPointData>\n    <PPoints>\n      <PDataArray type="Float32" '
                'NumberOfComponents="3"/>\n    </PPoints>\n')
        for p in pieces:
            f.write('    <Piece Source="%s"/>\n' % os.path.basename(p))
        f.write("  </PUnstructuredGrid>\n</VTKFile>\n")


def write_pvd(path, files, times=None):
    times = times if times is not None else range(len(files))
    with open(path, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
                'ByteOrder="LittleEndian">\n  <Collection>\n')
        for t, p in zip(times, files):
            f.write('    <DataSet timestep="%s" group="" part="0" file="%s"/>\n' % (t, os.path.basename(p)))
        f.write("  </Collection>\n</VTKFile>\n")

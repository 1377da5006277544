#!/usr/bin/python3
"""Band analysis on synthetic fields of known width, inclination and count.

    /usr/bin/python3 tests/regression/band_analysis_synthetic.py [SOURCE_DIR]

Writes meshes like deal.II's output (every cell with its own four vertices,
binary zlib-compressed base64 arrays; cell fields constant on a cell) and
profile CSVs, runs scripts/band_analysis.py and scripts/band_sweep.py (the
latter with a stand-in for cosserat that writes a ridge whose width is a
known function of the internal length), and checks the results:

- width (FWHM perpendicular to the band) within 3 % of the true one,
- inclination within 1 degree, position within one cell size,
- the number of bands and their signs exactly,
- exit status 2 without a Python traceback for a file without a band, a
  missing file and a missing field,
- the sweep's least-squares line through exact points to 1e-9 and through
  the stand-in's results within 3 % (slope) and 0.3 mm (intercept).
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

SRC = os.path.abspath(sys.argv[1] if __name__ == "__main__" and len(sys.argv) > 1
                      else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCRIPTS = os.path.join(SRC, "scripts")
sys.path.insert(0, SCRIPTS)
import vtu_io  # noqa: E402
import band_sweep  # noqa: E402

PY = sys.executable
FWHM_TO_SIGMA = 1.0 / (2.0 * math.sqrt(2.0 * math.log(2.0)))
failures = []


def check(ok, what):
    print("%s: %s" % ("ok  " if ok else "FAIL", what))
    if not ok:
        failures.append(what)


def close(value, expected, tol, what, relative=False):
    err = abs(value - expected) / (abs(expected) if relative else 1.0)
    check(err <= tol, "%s = %.5g, expected %.5g (%s %.3g)" % (what, value, expected,
                                                            "relative tolerance" if relative else "tolerance", tol))


def rectangle(width, height, h):
    """Cells of a width x height rectangle of h-sized squares, each with its own vertices."""
    nx, ny = int(round(width / h)), int(round(height / h))
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    x0, y0 = (i.ravel() * h), (j.ravel() * h)
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float) * h
    pts = np.stack([np.column_stack([x0 + cx, y0 + cy]) for cx, cy in corners], axis=1).reshape(-1, 2)
    cells = np.arange(len(pts)).reshape(-1, 4)
    return pts, cells


def ridge(x, y, x0, y0, angle_deg, fwhm, amplitude):
    """Gaussian ridge along the line through (x0, y0) at angle_deg to the x axis."""
    a = math.radians(angle_deg)
    dist = -(x - x0) * math.sin(a) + (y - y0) * math.cos(a)
    return amplitude * np.exp(-0.5 * (dist / (fwhm * FWHM_TO_SIGMA)) ** 2)


def fields(pts, cells, func):
    """A point field (values at the vertices) and a cell field (value at the
    cell centre on its four vertices), as deal.II writes them."""
    point = func(pts[:, 0], pts[:, 1])
    centre = pts[cells].mean(axis=1)
    cell = np.repeat(func(centre[:, 0], centre[:, 1]), 4)
    return point, cell


def write_result(folder, pts, cells, data, pieces=1, extra_steps=0):
    """solution.pvd -> solution_00000.pvtu -> solution_00000.N.vtu pieces."""
    os.makedirs(folder, exist_ok=True)
    split = np.array_split(np.arange(len(cells)), pieces)
    names = []
    for k, idx in enumerate(split):
        vids = cells[idx].ravel()
        name = os.path.join(folder, "solution_00000.%d.vtu" % k)
        vtu_io.write_vtu(name, pts[vids], np.arange(len(vids)).reshape(-1, 4),
                         {n: v[vids] for n, v in data.items()})
        names.append(name)
    vtu_io.write_pvtu(os.path.join(folder, "solution_00000.pvtu"), names, list(data))
    files = ["solution_00000.pvtu"]
    for s in range(extra_steps):  # later steps: the same mesh with zero fields
        name = os.path.join(folder, "solution_%05d.0.vtu" % (s + 1))
        vtu_io.write_vtu(name, pts, cells, {n: 0 * v for n, v in data.items()})
        vtu_io.write_pvtu(os.path.join(folder, "solution_%05d.pvtu" % (s + 1)), [name], list(data))
        files.append("solution_%05d.pvtu" % (s + 1))
    vtu_io.write_pvd(os.path.join(folder, "solution.pvd"), files)
    return os.path.join(folder, "solution.pvd")


def analyse(path, *options):
    out = os.path.join(os.path.dirname(path), "bands_%d.csv" % abs(hash(options)))
    cmd = [PY, os.path.join(SCRIPTS, "band_analysis.py"), path, "--csv", out] + list(options)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    rows = []
    if proc.returncode == 0:
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
    return proc, rows


def run_case_single_ridge(tmp):
    # 25 x 100 mm, h = 0.5 mm, a ridge at 55 deg through (12.5, 50), FWHM 6 mm,
    # on a background of 0.01
    pts, cells = rectangle(25, 100, 0.5)
    f = lambda x, y: 0.01 + ridge(x, y, 12.5, 50, 55, 6.0, 0.1)  # noqa: E731
    point, cell = fields(pts, cells, f)
    disp = np.zeros((len(pts), 3))
    path = write_result(os.path.join(tmp, "single"), pts, cells,
                        {"displacement": disp, "omega": point, "accumulated_deviatoric_strain": cell},
                        pieces=2, extra_steps=1)
    for field in ("omega", "accumulated_deviatoric_strain"):
        proc, rows = analyse(path, "--field", field, "--step", "0", "--png", os.path.join(tmp, "single.png"))
        check(proc.returncode == 0, "single ridge (%s): exit 0 (stderr: %s)" % (field, proc.stderr.strip()))
        if not rows:
            continue
        check(len(rows) == 1, "single ridge (%s): 1 band (found %d)" % (field, len(rows)))
        b = rows[0]
        close(float(b["width_mm"]), 6.0, 0.03, "single ridge (%s): width [mm]" % field, relative=True)
        close(float(b["inclination_deg"]), 55.0, 1.0, "single ridge (%s): inclination [deg]" % field)
        close(float(b["centre_x"]), 12.5, 0.5, "single ridge (%s): x at mid-height [mm]" % field)
        check(int(b["sign"]) == 1, "single ridge (%s): sign +" % field)
        close(float(b["baseline"]), 0.01, 0.002, "single ridge (%s): baseline" % field)
    check(os.path.isfile(os.path.join(tmp, "single.png")), "single ridge: PNG written")
    # the same ridge per cross-section baseline, and a falling band (-55 deg)
    proc, rows = analyse(path, "--step", "0", "--baseline", "section")
    check(proc.returncode == 0 and len(rows) == 1, "single ridge, --baseline section: 1 band")
    if rows:
        close(float(rows[0]["width_mm"]), 6.0, 0.03, "single ridge, --baseline section: width [mm]", relative=True)
    # step -1 of the .pvd holds zero fields: no band, exit 2
    proc, rows = analyse(path)
    check(proc.returncode == 2 and "no band" in proc.stderr and "Traceback" not in proc.stderr,
          "last step with a zero field: exit 2, 'no band' (got %d: %s)" % (proc.returncode, proc.stderr.strip()))


def run_case_falling_ridge(tmp):
    # 40 x 80 mm, h = 0.5, FWHM 4 mm at -62 deg through (20, 40), negative,
    # as one .vtu; position at y = 30
    pts, cells = rectangle(40, 80, 0.5)
    f = lambda x, y: -ridge(x, y, 20, 40, -62, 4.0, 0.05)  # noqa: E731
    point, _ = fields(pts, cells, f)
    folder = os.path.join(tmp, "falling")
    os.makedirs(folder)
    path = os.path.join(folder, "field.vtu")
    vtu_io.write_vtu(path, pts, cells, {"omega": point})
    proc, rows = analyse(path, "--reference-y", "30")
    check(proc.returncode == 0 and len(rows) == 1, "falling ridge: 1 band (%s)" % proc.stderr.strip())
    if rows:
        b = rows[0]
        close(float(b["width_mm"]), 4.0, 0.03, "falling ridge: width [mm]", relative=True)
        close(float(b["inclination_deg"]), -62.0, 1.0, "falling ridge: inclination [deg]")
        close(float(b["centre_x"]), 20 + (30 - 40) / math.tan(math.radians(-62)), 0.5, "falling ridge: x at y = 30 [mm]")
        check(int(b["sign"]) == -1, "falling ridge: sign -")


def run_case_two_bands(tmp):
    # 25 x 100 mm: two parallel bands at 55 deg of opposite sign, through
    # (12.5, 30) (+, FWHM 5 mm) and (12.5, 70) (-, FWHM 4 mm), and the
    # cell-field (ascii .vtu) version of the same
    pts, cells = rectangle(25, 100, 0.5)
    f = lambda x, y: ridge(x, y, 12.5, 30, 55, 5.0, 0.1) - ridge(x, y, 12.5, 70, 55, 4.0, 0.08)  # noqa: E731
    point, cell = fields(pts, cells, f)
    folder = os.path.join(tmp, "two")
    os.makedirs(folder)
    path = os.path.join(folder, "two.vtu")
    vtu_io.write_vtu(path, pts, cells, {"omega": point, "relative_rotation": cell}, ascii=True)
    for field in ("omega", "relative_rotation"):
        proc, rows = analyse(path, "--field", field)
        check(proc.returncode == 0 and len(rows) == 2,
              "two bands (%s): 2 bands (found %d; %s)" % (field, len(rows), proc.stderr.strip()))
        if len(rows) != 2:
            continue
        by_sign = {int(r["sign"]): r for r in rows}
        check(sorted(by_sign) == [-1, 1], "two bands (%s): signs + and -" % field)
        if sorted(by_sign) != [-1, 1]:
            continue
        for s, w, y0 in ((1, 5.0, 30.0), (-1, 4.0, 70.0)):
            b = by_sign[s]
            close(float(b["width_mm"]), w, 0.03, "two bands (%s), band %+d: width [mm]" % (field, s), relative=True)
            close(float(b["inclination_deg"]), 55.0, 1.0, "two bands (%s), band %+d: inclination [deg]" % (field, s))
            x_mid = 12.5 + (50 - y0) / math.tan(math.radians(55))
            close(float(b["centre_x"]), x_mid, 0.5, "two bands (%s), band %+d: x at mid-height [mm]" % (field, s))


def run_case_crossing(tmp):
    # 60 x 60 mm: an X of two bands (+55 deg and -55 deg through the centre)
    pts, cells = rectangle(60, 60, 0.5)
    f = lambda x, y: np.maximum(ridge(x, y, 30, 30, 55, 5.0, 1.0), ridge(x, y, 30, 30, -55, 5.0, 1.0))  # noqa: E731
    point, _ = fields(pts, cells, f)
    folder = os.path.join(tmp, "cross")
    os.makedirs(folder)
    path = os.path.join(folder, "cross.vtu")
    vtu_io.write_vtu(path, pts, cells, {"accumulated_deviatoric_strain": point})
    proc, rows = analyse(path, "--field", "accumulated_deviatoric_strain")
    check(proc.returncode == 0 and len(rows) == 2, "crossing bands: 2 bands (found %d)" % len(rows))
    if len(rows) == 2:
        incl = sorted(float(r["inclination_deg"]) for r in rows)
        close(incl[0], -55.0, 1.0, "crossing bands: first inclination [deg]")
        close(incl[1], 55.0, 1.0, "crossing bands: second inclination [deg]")
        for r in rows:
            close(float(r["width_mm"]), 5.0, 0.03, "crossing bands: width [mm]", relative=True)


def write_profile(path, y, omega):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["y", "u1", "u2", "omega"])
        for yy, om in zip(y, omega):
            w.writerow(["%.6g" % yy, "%.6g" % (0.01 * yy), "0", "%.9g" % om])


def run_case_profile(tmp):
    # three alternating bands in omega(y), y in [0, 40] every 0.1 mm:
    # + at 8 (FWHM 3), - at 20 (FWHM 4), + at 32 (FWHM 2.5, weaker)
    y = np.linspace(0, 40, 401)
    g = lambda y0, w, a: a * np.exp(-0.5 * ((y - y0) / (w * FWHM_TO_SIGMA)) ** 2)  # noqa: E731
    omega = g(8, 3.0, 0.05) - g(20, 4.0, 0.06) + g(32, 2.5, 0.03)
    folder = os.path.join(tmp, "profile")
    os.makedirs(folder)
    path = os.path.join(folder, "profile.csv")
    write_profile(path, y, omega)
    proc, rows = analyse(folder, "--png", os.path.join(folder, "profile.png"))  # a folder: its profile.csv
    check(proc.returncode == 0 and len(rows) == 3, "profile: 3 bands (found %d; %s)" % (len(rows), proc.stderr.strip()))
    check("alternating" in proc.stdout, "profile: reported as alternating")
    if len(rows) == 3:
        rows.sort(key=lambda r: float(r["centre_y"]))
        check([int(r["sign"]) for r in rows] == [1, -1, 1], "profile: signs + - +")
        for r, (y0, w) in zip(rows, ((8, 3.0), (20, 4.0), (32, 2.5))):
            close(float(r["width_mm"]), w, 0.03, "profile band at y = %g: width [mm]" % y0, relative=True)
            close(float(r["centre_y"]), y0, 0.05, "profile band at y = %g: centre [mm]" % y0)
    # scrambled row order and a higher threshold: the weak band drops out
    order = np.random.default_rng(1).permutation(len(y))
    path2 = os.path.join(folder, "profile_shuffled.csv")
    write_profile(path2, y[order], omega[order])
    proc, rows = analyse(path2, "--threshold", "0.6")
    check(proc.returncode == 0 and len(rows) == 2, "profile, threshold 0.6: 2 bands (found %d)" % len(rows))
    # a linear omega(y) has its maximum at an end: no band
    path3 = os.path.join(folder, "linear.csv")
    write_profile(path3, y, 0.001 * y)
    proc, rows = analyse(path3)
    check(proc.returncode == 2 and "no band" in proc.stderr and "Traceback" not in proc.stderr,
          "linear profile: exit 2, no band (got %d)" % proc.returncode)


def run_case_no_band(tmp):
    pts, cells = rectangle(25, 100, 0.5)
    folder = os.path.join(tmp, "none")
    os.makedirs(folder)
    rng = np.random.default_rng(7)
    cases = {
        "constant": np.full(len(pts), 0.02),
        "linear gradient": 0.001 * pts[:, 1] + 0.0003 * pts[:, 0],
        "cell noise": np.repeat(rng.normal(0.0, 0.01, len(cells)), 4),
    }
    for name, v in cases.items():
        path = os.path.join(folder, name.replace(" ", "_") + ".vtu")
        vtu_io.write_vtu(path, pts, cells, {"omega": v})
        proc, rows = analyse(path)
        check(proc.returncode == 2 and "no band" in proc.stderr and "Traceback" not in proc.stderr,
              "%s field: exit 2, 'no band' (got %d: %s)" % (name, proc.returncode, proc.stderr.strip()[-200:]))
    # user errors
    proc, _ = analyse(os.path.join(folder, "missing.pvd"))
    check(proc.returncode == 2 and "not found" in proc.stderr and "Traceback" not in proc.stderr,
          "missing file: exit 2, 'not found'")
    proc, _ = analyse(os.path.join(folder, "constant.vtu"), "--field", "T99")
    check(proc.returncode == 2 and "no field 'T99'" in proc.stderr and "Traceback" not in proc.stderr,
          "missing field: exit 2, names the field")
    bad = os.path.join(folder, "bad.vtu")
    with open(bad, "w") as f:
        f.write("<VTKFile><UnstructuredGrid>")
    proc, _ = analyse(bad)
    check(proc.returncode == 2 and "Traceback" not in proc.stderr, "broken file: exit 2 without a traceback")


def run_case_reader(tmp):
    # round trip of the binary compressed format, and the real layout of a
    # deal.II file header (UInt32 block header, then the zlib block)
    pts, cells = rectangle(2, 1, 0.5)
    v = np.linspace(-1, 1, len(pts))
    path = os.path.join(tmp, "rt.vtu")
    vtu_io.write_vtu(path, pts, cells, {"omega": v})
    m = vtu_io.read_result(path)
    check(np.allclose(m.points[:, :2], pts) and np.array_equal(m.cells, cells)
          and np.allclose(m.fields["omega"], v, atol=1e-7), "VTU round trip: points, cells and field")
    path = os.path.join(tmp, "rt_cell.vtu")
    vtu_io.write_vtu(path, pts, cells, cell_data={"T22": np.arange(len(cells), dtype=float)})
    m = vtu_io.read_result(path)
    check(np.allclose(m.cell_value("T22"), np.arange(len(cells))) and m.is_cell_field("T22"),
          "VTU with CellData: read as a cell field")


def run_case_sweep(tmp):
    # least squares through exact and hand-computed points
    s, c, r2 = band_sweep.least_squares([0.5, 1, 2, 4], [9.0, 14.0, 24.0, 44.0])
    check(abs(s - 10) < 1e-9 and abs(c - 4) < 1e-9 and abs(r2 - 1) < 1e-12,
          "least squares through w = 10 l + 4: slope %.12g, intercept %.12g" % (s, c))
    s, c, r2 = band_sweep.least_squares([1, 2, 3], [14, 25, 34])
    check(abs(s - 10) < 1e-9 and abs(c - 13 / 3) < 1e-9 and abs(r2 - 200 / 200.6666666666667) < 1e-9,
          "least squares through (1,14), (2,25), (3,34): slope %.12g (10), intercept %.12g (4.3333)" % (s, c))
    # the sweep driver with a stand-in for cosserat: a ridge of FWHM 2 l + 3 mm
    # at 50 deg (h changes nothing), used_parameters.prm with l, h and angles
    fake = os.path.join(tmp, "fake_cosserat")
    with open(fake, "w") as f:
        f.write("""#!%s
import os, sys
sys.path.insert(0, %r)
sys.path.insert(0, %r)
import numpy as np
import band_analysis_synthetic as t
sets = dict(a.split("=", 1) for a in sys.argv[3::2])
l = float(sets["Material normal/Internal length"]); h = float(sets.get("Biaxial test/Mesh size", "0.5"))
out = sets["Output/Directory"]
pts, cells = t.rectangle(25, 100, h)
f = lambda x, y: t.ridge(x, y, 12.5, 50, 50, 2 * l + 3, 0.1)
point, cell = t.fields(pts, cells, f)
t.write_result(out, pts, cells, {"omega": point})
with open(os.path.join(out, "used_parameters.prm"), "w") as p:
    p.write("subsection Biaxial test\\n  set Mesh size = %%g\\nend\\n" %% h)
    p.write("subsection Material normal\\n  set Internal length = %%g\\n  set Law = micropolar hypoplastic\\n" %% l)
    p.write("  subsection Micropolar hypoplastic\\n    set Friction angle = 35\\n    set Dilatancy angle = 10\\n"
            "  end\\nend\\n")
print("fake cosserat", l, h)
""" % (PY, SCRIPTS, os.path.dirname(os.path.abspath(__file__))))
    os.chmod(fake, 0o755)
    prm = os.path.join(tmp, "fake.prm")
    with open(prm, "w") as f:
        f.write("set Problem = biaxial\n")
    out = os.path.join(tmp, "sweep")
    cmd = [PY, os.path.join(SCRIPTS, "band_sweep.py"), prm, "--cosserat", fake, "--out", out,
           "--vary", "Material normal/Internal length=0.5,1,2,4", "--vary", "Biaxial test/Mesh size=0.5"]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    check(proc.returncode == 0, "sweep with the stand-in: exit 0 (%s)" % proc.stderr.strip()[-300:])
    table = os.path.join(out, "sweep.csv")
    rows = list(csv.DictReader(open(table))) if os.path.isfile(table) else []
    check(len(rows) == 4, "sweep: 4 rows in sweep.csv")
    if len(rows) == 4:
        ls = [float(r["l"]) for r in rows]
        ws = [float(r["width_mm"]) for r in rows]
        for l, w in zip(ls, ws):
            close(w, 2 * l + 3, 0.03, "sweep: width at l = %g [mm]" % l, relative=True)
        s, c, _ = band_sweep.least_squares(ls, ws)
        close(s, 2.0, 0.03, "sweep: slope of width against l", relative=True)
        close(c, 3.0, 0.3, "sweep: intercept [mm]")
        check("width = %.4g l %+.4g mm" % (s, c) in proc.stdout, "sweep: the fit is printed")
        check(all(abs(float(r["inclination_deg"]) - 50) <= 1 for r in rows), "sweep: inclinations 50 +- 1 deg")
    check(os.path.isfile(os.path.join(out, "width_vs_l.png")), "sweep: width_vs_l.png written")
    check("Coulomb 62.50" in proc.stdout, "sweep: Coulomb angle from used_parameters.prm")
    # a second call does not run finished variants again
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    check(proc.stdout.count("not run again") == 4 and "fake cosserat" not in proc.stdout,
          "sweep: finished variants are skipped")
    # --analyse-only runs nothing and tabulates the same widths
    proc = subprocess.run(cmd + ["--analyse-only", "--cosserat", "/nonexistent"], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, universal_newlines=True)
    rows2 = list(csv.DictReader(open(table))) if os.path.isfile(table) else []
    check(proc.returncode == 0 and "fake cosserat" not in proc.stdout and len(rows2) == 4
          and [r["width_mm"] for r in rows2] == [r["width_mm"] for r in rows],
          "sweep --analyse-only: no run, the same table")
    # two mesh sizes: mesh_dependence.png
    cmd2 = cmd[:-4] + ["--vary", "Material normal/Internal length=1", "--vary", "Biaxial test/Mesh size=1,0.5"]
    proc = subprocess.run(cmd2, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    check(proc.returncode == 0 and os.path.isfile(os.path.join(out, "mesh_dependence.png")),
          "sweep over two mesh sizes: mesh_dependence.png")


def main():
    with tempfile.TemporaryDirectory(prefix="band_analysis_") as tmp:
        run_case_reader(tmp)
        run_case_single_ridge(tmp)
        run_case_falling_ridge(tmp)
        run_case_two_bands(tmp)
        run_case_crossing(tmp)
        run_case_profile(tmp)
        run_case_no_band(tmp)
        run_case_sweep(tmp)
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Find the shear band(s) of a cosserat result: centre line, inclination, position, width.

    /usr/bin/python3 scripts/band_analysis.py results/biaxial/solution.pvd
    /usr/bin/python3 scripts/band_analysis.py results/biaxial/solution.pvd --field accumulated_deviatoric_strain --png band.png
    /usr/bin/python3 scripts/band_analysis.py results/biaxial/solution_00040.pvtu --field relative_rotation --csv bands.csv
    /usr/bin/python3 scripts/band_analysis.py results/periodic/profile.csv      # omega(y) of periodic shear

Input: a .pvd (the last step, or --step N: index in the .pvd), a .pvtu, a
.vtu, a result directory (its solution.pvd, else profile.csv), or a profile
CSV with the header y,u1,u2,omega (nodal values along a vertical line, for
one-dimensional periodic shear; the bands are horizontal layers).

Definitions (docs/band_analysis.md):
- c, the background: by default (--baseline median) the median of the field
  over the specimen area for fields, 0 for profiles (--baseline zero); or a
  given number. A band of sign s (+1 or -1) is measured on
  g = max(s (f - c), 0).
- Detection (fields): the median of |f - c| along straight lines (all
  directions in 1 degree steps, lines at least --min-line = 0.9 of the
  shorter specimen side long) is largest on a candidate line; the search
  stops when that median does not stand out of the median of the parallel
  lines by more than 6 times their noise (1.4826 median absolute deviation
  of the differences of lines two cells apart, divided by sqrt 2). A
  candidate is a band when at least --min-sections (0.4) of its
  cross-sections have two half-maximum points and its measured part (the
  span of those sections) is at least --min-aspect (1.5) times its width;
  otherwise it is blanked out and the search goes on (at most
  --max-candidates = 12 lines). Found bands are blanked out (a strip of one
  width on either side of the centre line); further bands count while their
  height is at least --threshold times the first's.
- Cross-sections: perpendicular to the current centre line, every
  max(h/2, length/400) along it. In each section the maximum M of g is taken
  within half a band width (at least 4 samples, h/4 apart) of the centre line; the
  baseline B is 0 (the background c), or with --baseline section the larger
  of the two minima of g within 1.5 widths on either side; the two points
  where g falls to B + (M - B)/2, walking outwards from the maximum, are
  found by linear interpolation. A section is discarded when g leaves the
  specimen before falling to that level. The section's width is the distance
  of the two points, its centre their midpoint.
- Centre line: the total-least-squares line through the section centres
  that lie within half a width of the current line (then those more than 3
  robust deviations, and at least one grid step, off the first fit are
  dropped), iterated with new sections until the angle changes by less than
  0.01 degree. Inclination: its angle to the x axis in (-90, 90], positive
  when rising to the right. Position: where it crosses y = --reference-y
  (default: mid-height of the specimen; x = mid-width for bands flatter than
  10 degrees), and its end points where it leaves the specimen.
- Width: the median of the section widths (quartiles reported too);
  maximum and baseline: the medians of M and B, in field units.
- Sign: the sign of f - c on the band.
Profiles: every local maximum of |f - c| whose prominence is at least
--threshold times the largest |f - c| is a band (a maximum at an end of the
profile is not: it has no outer half-maximum point); width = distance of the
two half-maximum points of g, searched between the neighbouring bands.

Exit status: 0 with at least one band, 2 on bad input or when no band is found.
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu_io  # noqa: E402
from vtu_io import InputError  # noqa: E402

CELL_FIELDS = ("T11", "T22", "T33", "T12", "T21", "M31", "M32", "void_ratio",
               "accumulated_deviatoric_strain", "continuum_rotation", "relative_rotation", "mpi_rank")


class NoBand(Exception):
    pass


# --------------------------------------------------------------------------
# fields on a mesh


class Field2D:
    """A field of a mesh, sampled anywhere: linear on the two triangles of
    each cell from the cell's own vertex values (a cell field is constant on
    its cell). NaN outside the mesh."""

    def __init__(self, mesh, name, deformed=False):
        import matplotlib.tri as mtri
        values = mesh.field(name)
        if values.ndim > 1:
            raise InputError("field '%s' has %d components; choose a scalar field" % (name, values.shape[1]))
        pts = mesh.points[:, :2].copy()
        scale = float(np.abs(pts).max()) or 1.0
        key = np.round(pts / (1e-7 * scale)).astype(np.int64)
        _, first, merged = np.unique(key, axis=0, return_index=True, return_inverse=True)
        merged = merged.ravel()
        xy = pts[first]
        if deformed:
            disp = mesh.field("displacement")[:, :2]
            d = np.zeros_like(xy)
            n = np.bincount(merged, minlength=len(xy)).astype(float)
            for k in range(2):
                d[:, k] = np.bincount(merged, weights=disp[:, k], minlength=len(xy)) / n
            xy = xy + d
        cells = mesh.cells
        if cells.shape[1] == 4:
            tris = np.concatenate([cells[:, [0, 1, 2]], cells[:, [0, 2, 3]]])
            self.cell_of_tri = np.concatenate([np.arange(len(cells))] * 2)
        elif cells.shape[1] == 3:
            tris = cells
            self.cell_of_tri = np.arange(len(cells))
        else:
            raise InputError("%s: cells with %d vertices are not supported" % (mesh.source, cells.shape[1]))
        self.orig_tris = tris
        self.xy = xy
        self.tri = mtri.Triangulation(xy[:, 0], xy[:, 1], merged[tris])
        self.finder = self.tri.get_trifinder()
        self.values = values
        self.mesh = mesh
        self.name = name
        self.cell_polys = xy[merged[cells]]
        self.cell_values = values[cells].mean(axis=1)
        area = 0.5 * np.abs(np.cross(xy[merged[tris[:, 1]]] - xy[merged[tris[:, 0]]],
                                     xy[merged[tris[:, 2]]] - xy[merged[tris[:, 0]]]))
        cell_area = np.bincount(self.cell_of_tri, weights=area)
        self.h = float(np.median(np.sqrt(cell_area)))
        self.area_weights = cell_area
        self.xmin, self.ymin = xy.min(axis=0)
        self.xmax, self.ymax = xy.max(axis=0)

    def sample(self, x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        out = np.full(x.shape, np.nan)
        ok = np.isfinite(x) & np.isfinite(y)
        t = np.full(x.shape, -1)
        t[ok] = self.finder(x[ok], y[ok])
        inside = t >= 0
        if np.any(inside):
            ti = t[inside]
            tv = self.tri.triangles[ti]
            p0, p1, p2 = self.xy[tv[:, 0]], self.xy[tv[:, 1]], self.xy[tv[:, 2]]
            det = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p2[:, 0] - p0[:, 0]) * (p1[:, 1] - p0[:, 1])
            dx, dy = x[inside] - p0[:, 0], y[inside] - p0[:, 1]
            l1 = (dx * (p2[:, 1] - p0[:, 1]) - dy * (p2[:, 0] - p0[:, 0])) / det
            l2 = ((p1[:, 0] - p0[:, 0]) * dy - (p1[:, 1] - p0[:, 1]) * dx) / det
            ov = self.orig_tris[ti]
            v = self.values
            out[inside] = (1 - l1 - l2) * v[ov[:, 0]] + l1 * v[ov[:, 1]] + l2 * v[ov[:, 2]]
        return out.reshape(shape)

    def weighted_median(self):
        v, w = self.cell_values, self.area_weights
        order = np.argsort(v)
        cw = np.cumsum(w[order])
        return float(v[order][np.searchsorted(cw, 0.5 * cw[-1])])


def robust_sigma(a):
    a = a[np.isfinite(a)]
    if len(a) == 0:
        return 0.0
    return 1.4826 * float(np.median(np.abs(a - np.median(a))))


class Band:
    pass


def line_points(alpha, p, t):
    """Points along the line n.x = p (n = (cos alpha, sin alpha)) at parameter t."""
    n = np.array([math.cos(alpha), math.sin(alpha)])
    d = np.array([-n[1], n[0]])
    return p * n[None, :] + t[:, None] * d[None, :]


def chord(F, alpha, p, step):
    """The part of the line inside the specimen: parameters t0 < t1 along d."""
    diag = math.hypot(F.xmax - F.xmin, F.ymax - F.ymin)
    cx, cy = 0.5 * (F.xmin + F.xmax), 0.5 * (F.ymin + F.ymax)
    n = np.array([math.cos(alpha), math.sin(alpha)])
    d = np.array([-n[1], n[0]])
    tc = cx * d[0] + cy * d[1]
    t = np.arange(tc - diag, tc + diag, step)
    xy = line_points(alpha, p, t)
    v = F.sample(xy[:, 0], xy[:, 1])
    ok = np.flatnonzero(np.isfinite(v))
    if len(ok) == 0:
        return None
    return t[ok[0]], t[ok[-1]]


def half_max_crossings(g, i, level):
    """Walking outwards from index i, the fractional indices where g falls
    below level on either side; None when g ends (NaN or array end) first."""
    n = len(g)
    j = i
    while j > 0 and np.isfinite(g[j - 1]) and g[j - 1] >= level:
        j -= 1
    if j == 0 or not np.isfinite(g[j - 1]):
        return None
    left = (j - 1) + (level - g[j - 1]) / (g[j] - g[j - 1])
    k = i
    while k < n - 1 and np.isfinite(g[k + 1]) and g[k + 1] >= level:
        k += 1
    if k == n - 1 or not np.isfinite(g[k + 1]):
        return None
    right = k + (g[k] - level) / (g[k] - g[k + 1])
    return left, right


def measure(F, alpha, p, sign, c, width0, grid, section_baseline):
    """Cross-sections of one band about the line (alpha, p); refines the line."""
    diag = math.hypot(F.xmax - F.xmin, F.ymax - F.ymin)
    width = width0
    dt = grid / 2
    band = None
    for _ in range(8):
        ch = chord(F, alpha, p, dt)
        if ch is None:
            return band
        t0, t1 = ch
        ds = max(grid, (t1 - t0) / 400)
        stations = np.arange(t0 + 0.5 * ds, t1, ds)
        half = min(diag, max(3 * width, 20 * grid))
        tt = np.arange(-half, half + dt / 2, dt)
        n = np.array([math.cos(alpha), math.sin(alpha)])
        foot = line_points(alpha, p, stations)
        X = foot[:, 0][:, None] + tt[None, :] * n[0]
        Y = foot[:, 1][:, None] + tt[None, :] * n[1]
        V = F.sample(X, Y)
        G = np.maximum(sign * (V - c), 0.0)
        G[~np.isfinite(V)] = np.nan
        centre_idx = len(tt) // 2
        search = max(int(round(0.5 * width / dt)), 4)
        side = int(round(1.5 * width / dt))
        centres, widths, maxima, bases = [], [], [], []
        for k in range(len(stations)):
            g = G[k]
            lo, hi = max(centre_idx - search, 0), min(centre_idx + search + 1, len(g))
            seg = g[lo:hi]
            if not np.any(np.isfinite(seg)):
                continue
            i = lo + int(np.nanargmax(seg))
            M = g[i]
            if not M > 0:
                continue
            B = 0.0
            if section_baseline:
                left = g[max(i - side, 0):i]
                right = g[i + 1:i + side + 1]
                if not (np.any(np.isfinite(left)) and np.any(np.isfinite(right))):
                    continue
                B = max(np.nanmin(left), np.nanmin(right))
            if not M > B:
                continue
            cr = half_max_crossings(g, i, B + 0.5 * (M - B))
            if cr is None:
                continue
            tl, tr = np.interp(cr[0], np.arange(len(tt)), tt), np.interp(cr[1], np.arange(len(tt)), tt)
            centres.append(foot[k] + 0.5 * (tl + tr) * n)
            widths.append(tr - tl)
            maxima.append(M)
            bases.append(B)
        if len(centres) < max(3, 0.1 * len(stations)):
            return band
        P = np.array(centres)
        # only centres within half a width of the current line take part
        # (a curved or branching ridge must not turn the line away from it)
        near = np.abs(P @ n - p) <= max(0.5 * width, grid)
        if near.sum() < max(3, 0.1 * len(stations)):
            return band
        new_alpha, new_p, keep = fit_line(P, grid, near)
        b = Band()
        b.sections, b.stations = int(keep.sum()), len(stations)
        w = np.array(widths)[keep]
        b.width = float(np.median(w))
        b.width_q25, b.width_q75 = (float(x) for x in np.percentile(w, [25, 75]))
        b.maximum = c + sign * float(np.median(np.array(maxima)[keep]))
        b.baseline = c + sign * float(np.median(np.array(bases)[keep]))
        b.points = P[keep]
        b.sign = sign
        # keep the normal in the upper half plane: alpha in [0, pi)
        if new_alpha < 0:
            new_alpha, new_p = new_alpha + math.pi, -new_p
        elif new_alpha >= math.pi:
            new_alpha, new_p = new_alpha - math.pi, -new_p
        change = abs(math.degrees(new_alpha - alpha))
        change = min(change, 180 - change)
        alpha, p, width = new_alpha, new_p, b.width
        b.alpha, b.p = alpha, p
        band = b
        if change < 0.01:
            break
    return band


def fit_line(P, grid, keep):
    """Total-least-squares line through P[keep], refitted without outliers:
    (alpha of the normal, p, mask of the points kept)."""
    keep = keep.copy()
    allowed = keep.copy()
    for _ in range(2):
        m = P[keep].mean(axis=0)
        _, _, vt = np.linalg.svd(P[keep] - m)
        nrm = vt[1]
        r = (P - m) @ nrm
        lim = max(3 * robust_sigma(r[keep]), grid)
        new_keep = allowed & (np.abs(r) <= lim)
        if new_keep.sum() < 3 or np.array_equal(new_keep, keep):
            break
        keep = new_keep
    m = P[keep].mean(axis=0)
    _, _, vt = np.linalg.svd(P[keep] - m)
    nrm = vt[1]
    alpha = math.atan2(nrm[1], nrm[0])
    return alpha, float(m @ nrm), keep


def radon_peak(X, Y, g, grid, min_len, cell):
    """Largest median of g along lines: (alpha, p, contrast, spread, profile width)."""
    ok = np.isfinite(g)
    x, y, w = X[ok], Y[ok], g[ok]
    # sorted by value once: a stable sort by line index below then orders
    # every line by value, as a lexsort would, at a fraction of its cost
    by_value = np.argsort(w, kind="stable")
    x, y, w = x[by_value], y[by_value], w[by_value]
    best = None
    nmin = max(min_len / grid, 3)
    for alpha in np.radians(np.arange(0.0, 180.0, 1.0)):
        pr = x * math.cos(alpha) + y * math.sin(alpha)
        p0 = pr.min()
        k = ((pr - p0) / grid).astype(np.int64)
        cnt = np.bincount(k)
        # median of g along every line: a blob that covers a part of a
        # line does not make it a band
        # (16-bit line indices sort by radix)
        order = np.argsort(k.astype(np.uint16) if len(cnt) < 65536 else k, kind="stable")
        starts = np.concatenate([[0], np.cumsum(cnt)[:-1]])
        mean = np.full(len(cnt), np.nan)
        good = cnt >= nmin
        mean[good] = w[order][starts[good] + cnt[good] // 2]
        if not np.any(good):
            continue
        i = int(np.nanargmax(mean))
        if best is None or mean[i] > best[0]:
            best = (mean[i], alpha, p0 + (i + 0.5) * grid, mean)
    if best is None:
        return None
    peak, alpha, p, prof = best
    fin = prof[np.isfinite(prof)]
    contrast = peak - float(np.median(fin))
    # noise of the line means: from differences of lines 2 cells apart (a
    # ramp or a step between two blocks is not noise)
    lag = max(int(math.ceil(2 * cell / grid)), 1)
    diffs = fin[lag:] - fin[:-lag] if len(fin) > lag else fin - fin
    spread = robust_sigma(diffs) / math.sqrt(2)
    # width of the mean profile at half its height above the median
    level = float(np.median(fin)) + 0.5 * contrast
    i = int(np.nanargmax(prof))
    cr = half_max_crossings(np.where(np.isfinite(prof), prof, -np.inf), i, level)
    width = (cr[1] - cr[0]) * grid if cr else 4 * grid
    return alpha, p, contrast, spread, width


def analyse_field(F, args):
    if args.baseline in ("median", "section"):
        c = F.weighted_median()
    elif args.baseline == "zero":
        c = 0.0
    else:
        c = float(args.baseline)
    grid = args.resolution if args.resolution else F.h / 2
    nx = int(math.ceil((F.xmax - F.xmin) / grid))
    ny = int(math.ceil((F.ymax - F.ymin) / grid))
    if nx * ny > 4e6:
        grid = math.sqrt((F.xmax - F.xmin) * (F.ymax - F.ymin) / 4e6)
        nx = int(math.ceil((F.xmax - F.xmin) / grid))
        ny = int(math.ceil((F.ymax - F.ymin) / grid))
    xs = F.xmin + (np.arange(nx) + 0.5) * grid
    ys = F.ymin + (np.arange(ny) + 0.5) * grid
    X, Y = np.meshgrid(xs, ys)
    V = F.sample(X, Y)
    G = np.abs(V - c)
    min_len = args.min_line * min(F.xmax - F.xmin, F.ymax - F.ymin)
    bands, notes = [], []
    attempts = 0
    while len(bands) < args.max_bands and attempts < args.max_candidates:
        attempts += 1
        peak = radon_peak(X, Y, G, grid, min_len, F.h)
        if peak is None:
            break
        alpha, p, contrast, spread, w0 = peak
        if not (contrast > 6 * spread and contrast > 1e-12 * (1 + np.nanmax(np.abs(V)))):
            if not bands:
                notes.append("the largest line mean of |f - c| stands %.3g above the median (noise %.3g): "
                             "not a band" % (contrast, spread))
            break
        dist = X * math.cos(alpha) + Y * math.sin(alpha) - p
        near = np.abs(dist) <= max(0.5 * w0, grid)
        sign = 1.0 if np.nansum((V - c)[near]) >= 0 else -1.0
        b = measure(F, alpha, p, sign, c, w0, grid, args.baseline == "section")
        if b is None:
            notes.append("the candidate line at %.1f deg has too few cross-sections with two half-maximum "
                         "points inside the specimen" % (math.degrees(alpha) - 90))
            G[np.abs(dist) <= max(0.5 * w0, 2 * grid)] = np.nan
            continue
        d = np.array([-math.sin(b.alpha), math.cos(b.alpha)])
        along = b.points @ d
        b.length = float(along.max() - along.min())
        reason = None
        if b.sections < args.min_sections * b.stations:
            reason = ("has two half-maximum points in %d of %d cross-sections only (less than --min-sections %g)"
                      % (b.sections, b.stations, args.min_sections))
        elif b.length < args.min_aspect * b.width:
            reason = ("is measured over %.3g mm only (less than --min-aspect %g widths)"
                      % (b.length, args.min_aspect))
        if reason:
            notes.append("the ridge at %.1f deg, %.3g mm wide, %s: not a band"
                         % (math.degrees(b.alpha) - 90, b.width, reason))
            dist = X * math.cos(b.alpha) + Y * math.sin(b.alpha) - b.p
            s_xy = X * d[0] + Y * d[1]
            G[(np.abs(dist) <= max(b.width, 2 * grid)) & (s_xy >= along.min() - b.width)
              & (s_xy <= along.max() + b.width)] = np.nan
            continue
        if bands and abs(b.maximum - b.baseline) < args.threshold * abs(bands[0].maximum - bands[0].baseline):
            break
        bands.append(b)
        dist = X * math.cos(b.alpha) + Y * math.sin(b.alpha) - b.p
        G[np.abs(dist) <= max(b.width, 2 * grid)] = np.nan
    for b in bands:
        finish_band(F, b, args)
    return bands, c, grid, notes


def finish_band(F, b, args):
    n = np.array([math.cos(b.alpha), math.sin(b.alpha)])
    d = np.array([-n[1], n[0]])
    if d[0] < 0 or (d[0] == 0 and d[1] < 0):
        d = -d
    b.inclination = math.degrees(math.atan2(d[1], d[0]))
    if b.inclination <= -90:
        b.inclination += 180
    step = F.h / 8
    t0, t1 = chord(F, b.alpha, b.p, step)
    ends = line_points(b.alpha, b.p, np.array([t0, t1]))
    ends = ends[np.argsort(ends[:, 0] + 1e-9 * ends[:, 1])]
    b.start, b.end = ends[0], ends[1]
    yref = args.reference_y if args.reference_y is not None else 0.5 * (F.ymin + F.ymax)
    xref = args.reference_x if args.reference_x is not None else 0.5 * (F.xmin + F.xmax)
    if (abs(b.inclination) >= 10 or args.reference_y is not None) and abs(n[0]) > 1e-9:
        # n.x = p with y = yref
        b.centre = np.array([(b.p - n[1] * yref) / n[0], yref])
        b.reference = "y = %g" % yref
    else:
        b.centre = np.array([xref, (b.p - n[0] * xref) / n[1]])
        b.reference = "x = %g" % xref


# --------------------------------------------------------------------------
# profiles (periodic shear)


def read_profile(path, field):
    if not os.path.isfile(path):
        raise InputError("file not found: %s" % path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise InputError("%s is empty" % path)
    header = [h.strip() for h in rows[0]]
    if "y" not in header:
        raise InputError("%s: expected a profile CSV with the header y,u1,u2,omega (found %s)"
                         % (path, ",".join(header)))
    if field not in header:
        raise InputError("no column '%s' in %s; available: %s" % (field, path, ", ".join(h for h in header if h != "y")))
    try:
        data = np.array([[float(r[header.index("y")]), float(r[header.index(field)])] for r in rows[1:] if r],
                        dtype=float)
    except (ValueError, IndexError) as e:
        raise InputError("%s: not a table of numbers (%s)" % (path, e))
    if len(data) < 3:
        raise InputError("%s: a profile needs at least 3 rows" % path)
    data = data[np.argsort(data[:, 0])]
    return data[:, 0], data[:, 1]


def analyse_profile(y, f, args):
    if args.baseline == "median":
        c = float(np.median(f))
    elif args.baseline in ("zero", "section", None):
        c = 0.0
    else:
        c = float(args.baseline)
    a = np.abs(f - c)
    notes = []
    top = float(a.max())
    if not top > 0:
        return [], c, ["|%s - %g| is zero everywhere" % (args.field, c)]
    n = len(a)
    peaks = []
    i = 0
    while i < n:
        j = i
        while j + 1 < n and a[j + 1] == a[i]:
            j += 1  # plateau i..j
        left_ok = i == 0 or a[i - 1] < a[i]
        right_ok = j == n - 1 or a[j + 1] < a[i]
        if left_ok and right_ok and a[i] > 0:
            k = (i + j) // 2
            # prominence: height above the higher of the lowest points
            # reached on either side before a higher value
            lo = k
            lmin = a[k]
            while lo > 0 and a[lo - 1] <= a[k]:
                lo -= 1
                lmin = min(lmin, a[lo])
            hi = k
            rmin = a[k]
            while hi < n - 1 and a[hi + 1] <= a[k]:
                hi += 1
                rmin = min(rmin, a[hi])
            base = max(lmin if lo > 0 else lmin, rmin if hi < n - 1 else rmin)
            prom = a[k] - base
            if prom >= args.threshold * top:
                peaks.append(k)
        i = j + 1
    bands = []
    for m, k in enumerate(peaks):
        if k == 0 or k == n - 1:
            notes.append("a maximum of |%s - c| at the end y = %g is not counted (no outer half-maximum point)"
                         % (args.field, y[k]))
            continue
        sign = 1.0 if f[k] - c > 0 else -1.0
        g = np.maximum(sign * (f - c), 0.0)
        lo = peaks[m - 1] if m > 0 else 0
        hi = peaks[m + 1] if m + 1 < len(peaks) else n - 1
        seg = g[lo:hi + 1].astype(float)
        i = k - lo
        B = 0.0
        if args.baseline == "section":
            B = max(seg[:i].min(), seg[i + 1:].min())
        M = seg[i]
        cr = half_max_crossings(seg, i, B + 0.5 * (M - B))
        b = Band()
        b.sign = sign
        b.maximum = c + sign * M
        b.baseline = c + sign * B
        b.inclination = 0.0
        b.sections, b.stations = 1, 1
        if cr is None:
            notes.append("the band at y = %g has no half-maximum point before its neighbours or the ends"
                         % y[k])
            b.width = b.width_q25 = b.width_q75 = float("nan")
            b.centre = np.array([0.0, y[k]])
        else:
            yl = np.interp(cr[0], np.arange(len(seg)), y[lo:hi + 1])
            yr = np.interp(cr[1], np.arange(len(seg)), y[lo:hi + 1])
            b.width = b.width_q25 = b.width_q75 = float(yr - yl)
            b.centre = np.array([0.0, 0.5 * (yl + yr)])
            b.edges = (yl, yr)
        b.peak_y = y[k]
        b.start, b.end = b.centre, b.centre
        b.reference = "profile"
        bands.append(b)
    return bands, c, notes


# --------------------------------------------------------------------------
# friction and dilatancy angles


def read_prm(path):
    """Entries of a deal.II parameter file as {"Sub/Sub/Entry": value}."""
    entries, stack = {}, []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            if line.startswith("subsection "):
                stack.append(line[len("subsection "):].strip())
            elif line == "end":
                if stack:
                    stack.pop()
            elif line.startswith("set ") and "=" in line:
                key, value = line[4:].split("=", 1)
                entries["/".join(stack + [key.strip()])] = value.strip()
    return entries


def angles_from_prm(path, material):
    """(phi, psi) of one material section, or None."""
    e = read_prm(path)
    law = e.get(material + "/Law")
    if law is None:
        return None
    sub = material + "/" + law[0].upper() + law[1:]
    phi, psi = e.get(sub + "/Friction angle"), e.get(sub + "/Dilatancy angle")
    if phi is None or psi is None:
        return None
    return float(phi), float(psi)


# --------------------------------------------------------------------------
# output


def sign_char(s):
    return "+" if s > 0 else "-"


def write_csv(path, bands, field, source):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["band", "centre_x", "centre_y", "inclination_deg", "width_mm", "sign", "width_q25_mm",
                    "width_q75_mm", "sections", "ridge_length_mm", "maximum", "baseline", "x_start", "y_start", "x_end", "y_end",
                    "field", "source"])
        for i, b in enumerate(bands, 1):
            w.writerow([i, "%.6g" % b.centre[0], "%.6g" % b.centre[1], "%.4f" % b.inclination, "%.6g" % b.width,
                        int(b.sign), "%.6g" % b.width_q25, "%.6g" % b.width_q75, b.sections,
                        "%.6g" % getattr(b, "length", float("nan")), "%.6g" % b.maximum,
                        "%.6g" % b.baseline, "%.6g" % b.start[0], "%.6g" % b.start[1], "%.6g" % b.end[0],
                        "%.6g" % b.end[1], field, source])


def plot_field_png(path, F, bands, field):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    w, h = F.xmax - F.xmin, F.ymax - F.ymin
    fig, ax = plt.subplots(figsize=(max(3.0, 8.0 * w / max(w, h)) + 1.5, max(3.0, 8.0 * h / max(w, h))))
    coll = PolyCollection(F.cell_polys, array=F.cell_values, cmap="viridis", edgecolors="none")
    ax.add_collection(coll)
    for i, b in enumerate(bands, 1):
        n = np.array([math.cos(b.alpha), math.sin(b.alpha)])
        seg = np.array([b.start, b.end])
        ax.plot(seg[:, 0], seg[:, 1], "r-", lw=1.2)
        for off in (-0.5 * b.width, 0.5 * b.width):
            ax.plot(seg[:, 0] + off * n[0], seg[:, 1] + off * n[1], "r--", lw=0.8)
        ax.plot(b.points[:, 0], b.points[:, 1], "w.", ms=1.5)
        ax.plot([b.centre[0]], [b.centre[1]], "ro", ms=4)
        ax.annotate("%d: %.1f deg, %.2f mm" % (i, b.inclination, b.width), b.centre,
                    textcoords="offset points", xytext=(6, 6), color="r", fontsize=8)
    ax.set_xlim(F.xmin, F.xmax)
    ax.set_ylim(F.ymin, F.ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title("%s: centre lines, width (FWHM)" % field, fontsize=9)
    fig.colorbar(coll, ax=ax, shrink=0.8)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def plot_profile_png(path, y, f, bands, field, c):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(4, 6))
    ax.plot(f, y, "k-", lw=1)
    ax.axvline(c, color="0.6", lw=0.6)
    for i, b in enumerate(bands, 1):
        if hasattr(b, "edges"):
            ax.axhspan(b.edges[0], b.edges[1], color="r" if b.sign > 0 else "b", alpha=0.15)
        ax.axhline(b.centre[1], color="r" if b.sign > 0 else "b", lw=0.8)
        ax.annotate("%d (%s): %.3g mm" % (i, sign_char(b.sign), b.width), (b.maximum, b.centre[1]), fontsize=8)
    ax.set_xlabel(field)
    ax.set_ylabel("y [mm]")
    ax.set_title("%s: bands (FWHM)" % field, fontsize=9)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


# --------------------------------------------------------------------------


def resolve(path):
    if os.path.isdir(path):
        for name in ("solution.pvd", "profile.csv"):
            if os.path.exists(os.path.join(path, name)):
                return os.path.join(path, name)
        raise InputError("%s holds neither solution.pvd nor profile.csv" % path)
    if not os.path.exists(path):
        raise InputError("file not found: %s" % path)
    return path


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Definitions and examples: docs/band_analysis.md")
    parser.add_argument("result", help=".pvd, .pvtu, .vtu, profile .csv, or a result directory")
    parser.add_argument("--field", help="field to analyse: omega (default), relative_rotation, "
                        "accumulated_deviatoric_strain, ... (profiles: a column, default omega)")
    parser.add_argument("--step", type=int, default=-1, help="index in the .pvd (default: -1, the last)")
    parser.add_argument("--deformed", action="store_true",
                        help="measure in the deformed configuration (points + displacement); default: reference")
    parser.add_argument("--baseline", default=None,
                        help="median (fields' default: area median of the field), zero (profiles' default), "
                        "section (per cross-section: larger of the two side minima), or a number")
    parser.add_argument("--threshold", type=float, default=0.3,
                        help="a further band must reach this fraction of the first band's height above the "
                        "baseline (profiles: prominence relative to the largest |f - c|); default 0.3")
    parser.add_argument("--min-line", type=float, default=0.9,
                        help="detection lines are at least this fraction of the shorter specimen side long "
                        "(default 0.9)")
    parser.add_argument("--max-candidates", type=int, default=12,
                        help="lines examined at most (default 12)")
    parser.add_argument("--min-sections", type=float, default=0.4,
                        help="a band needs two half-maximum points in at least this fraction of its "
                        "cross-sections (default 0.4)")
    parser.add_argument("--min-aspect", type=float, default=1.5,
                        help="a band must be measured over at least this many widths of its length (default 1.5)")
    parser.add_argument("--max-bands", type=int, default=4, help="at most this many bands (fields; default 4)")
    parser.add_argument("--resolution", type=float, help="detection grid step [mm] (default: half the cell size)")
    parser.add_argument("--reference-y", type=float, help="position: where the centre line crosses y = this "
                        "(default: mid-height)")
    parser.add_argument("--reference-x", type=float, help="for flat bands (< 10 deg): x of the position "
                        "(default: mid-width)")
    parser.add_argument("--phi", type=float, help="friction angle [deg] (default: from used_parameters.prm)")
    parser.add_argument("--psi", type=float, help="dilatancy angle [deg] (default: from used_parameters.prm)")
    parser.add_argument("--material", default=None,
                        help="section of used_parameters.prm with the angles (default: 'Material normal' "
                             "for the biaxial problem, 'Material' for periodic and simple shear)")
    parser.add_argument("--csv", help="write the bands to this CSV")
    parser.add_argument("--png", help="write a picture of the field with the centre lines and widths")
    parser.add_argument("-q", "--quiet", action="store_true", help="no summary on stdout")
    args = parser.parse_args(argv)
    try:
        return run(args)
    except InputError as e:
        print("band_analysis: error: %s" % e, file=sys.stderr)
        return 2
    except NoBand as e:
        print("band_analysis: no band found: %s" % e, file=sys.stderr)
        return 2


def run(args):
    path = resolve(args.result)
    is_profile = path.endswith(".csv")
    if args.field is None:
        args.field = "omega"
    if args.baseline is not None and args.baseline not in ("median", "zero", "section"):
        try:
            float(args.baseline)
        except ValueError:
            raise InputError("--baseline: expected median, zero, section or a number, not '%s'" % args.baseline)
    out = []
    if is_profile:
        y, f = read_profile(path, args.field)
        if args.baseline is None:
            args.baseline = "zero"
        bands, c, notes = analyse_profile(y, f, args)
        source, grid = path, None
        bands_ok = [b for b in bands if np.isfinite(b.width)]
    else:
        mesh = vtu_io.read_result(path, args.step)
        F = Field2D(mesh, args.field, args.deformed)
        if args.baseline is None:
            args.baseline = "median"
        bands, c, grid, notes = analyse_field(F, args)
        source = mesh.source
        bands_ok = bands
    out.append("band_analysis: %s, field %s%s" % (source, args.field,
               "" if is_profile or getattr(mesh, "time", None) is None else " (time %s)" % mesh.time))
    if is_profile:
        out.append("  profile: %d points, y from %g to %g mm; background c = %g (%s)"
                   % (len(y), y[0], y[-1], c, args.baseline))
    else:
        out.append("  mesh: %d cells, %.4g x %.4g mm (%s configuration), cell size %.3g mm, detection grid %.3g mm"
                   % (len(mesh.cells), F.xmax - F.xmin, F.ymax - F.ymin,
                      "deformed" if args.deformed else "reference", F.h, grid))
        out.append("  background c = %.6g (%s)%s" % (c, args.baseline,
                   "; baseline per cross-section" if args.baseline == "section" else ""))
    for note in notes:
        out.append("  note: " + note)
    if not bands_ok:
        if not args.quiet:
            print("\n".join(out))
        raise NoBand("%s in %s" % ("; ".join(notes) if notes else "no ridge of %s" % args.field, source))
    out.append("  bands: %d, signs %s%s" % (len(bands_ok), " ".join(sign_char(b.sign) for b in bands_ok),
               " (alternating)" if len(bands_ok) > 1 and all(bands_ok[i].sign != bands_ok[i + 1].sign
                                                            for i in range(len(bands_ok) - 1)) else ""))
    for i, b in enumerate(bands, 1):
        if is_profile:
            out.append("  band %d: sign %s, centre y = %.4g mm (peak at %.4g), width (FWHM) %.4g mm, "
                       "maximum %.4g, baseline %.4g" % (i, sign_char(b.sign), b.centre[1], b.peak_y, b.width,
                                                       b.maximum, b.baseline))
        else:
            out.append("  band %d: sign %s, inclination %.2f deg to the horizontal (%s), width (FWHM) %.4g mm "
                       "(quartiles %.4g, %.4g; %d of %d sections, over %.3g mm of the ridge)"
                       % (i, sign_char(b.sign), b.inclination,
                          "rising to the right" if b.inclination > 0 else "falling to the right",
                          b.width, b.width_q25, b.width_q75, b.sections, b.stations, b.length))
            out.append("          centre line through (%.4g, %.4g) [at %s], from (%.4g, %.4g) to (%.4g, %.4g); "
                       "maximum %.4g, baseline %.4g" % (b.centre[0], b.centre[1], b.reference, b.start[0],
                                                        b.start[1], b.end[0], b.end[1], b.maximum, b.baseline))
    phi, psi = args.phi, args.psi
    origin = "options"
    if phi is None or psi is None:
        prm = os.path.join(os.path.dirname(os.path.abspath(path)), "used_parameters.prm")
        if os.path.isfile(prm):
            material = args.material
            if material is None:
                problem = read_prm(prm).get("Problem", "biaxial")
                material = "Material normal" if problem == "biaxial" else "Material"
            got = angles_from_prm(prm, material)
            if got:
                phi = got[0] if phi is None else phi
                psi = got[1] if psi is None else psi
                origin = "%s, %s" % (prm, material)
    if phi is not None and psi is not None:
        out.append("  theories (phi = %g deg, psi = %g deg, from %s): Coulomb 45 + phi/2 = %.2f deg, "
                   "Roscoe 45 + psi/2 = %.2f deg, Arthur 45 + (phi + psi)/4 = %.2f deg"
                   % (phi, psi, origin, 45 + phi / 2, 45 + psi / 2, 45 + (phi + psi) / 4))
        if not is_profile:
            for i, b in enumerate(bands, 1):
                a = abs(b.inclination)
                out.append("    band %d: |inclination| %.2f deg; minus Coulomb %+.2f, Roscoe %+.2f, Arthur %+.2f"
                           % (i, a, a - (45 + phi / 2), a - (45 + psi / 2), a - (45 + (phi + psi) / 4)))
    elif not is_profile:
        out.append("  theories: give --phi and --psi (no used_parameters.prm with both angles next to the result)")
    if args.csv:
        write_csv(args.csv, bands, args.field, source)
        out.append("  wrote " + args.csv)
    if args.png:
        if is_profile:
            plot_profile_png(args.png, y, f, bands, args.field, c)
        else:
            plot_field_png(args.png, F, bands, args.field)
        out.append("  wrote " + args.png)
    if not args.quiet:
        print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

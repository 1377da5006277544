#!/usr/bin/python3
"""Draw the profiles across the layer of a DEM periodic shear test
(cosserat-dem, Test = periodic shear) and of the FE periodic shear (cosserat,
parameters/periodic_shear.prm) on one figure: the rotation omega and the
displacement u1/U over the height y/H, and report the shear band's thickness
in mean grain diameters.

    /usr/bin/python3 scripts/dem_fe_profiles.py results/dem_periodic_shear \\
        results/periodic_shear --output dem_fe_profiles.png

Arguments: the DEM result folder (or its profile.csv) and the FE result
folder (or its profile.csv). The band thickness is given three ways, all in
mean grain diameters d (the DEM's d_mean from its profile's header; --d50
[mm] overrides it, and is the d of the FE profile, default the DEM's), on
both profiles averaged over a running window of --window diameters (the DEM
bins are one diameter and noisy):
  - omega: the height over which |omega| exceeds half its largest value;
  - shear rate: the height over which du1/dy exceeds half its largest value;
  - u1: the height over which u1 goes from 10 % to 90 % of the top's U
    (0.8 H for a uniform shear).
Writes the PNG and prints one line per profile; exit 2 on unreadable input.
"""
import argparse
import csv
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(message):
    print("dem_fe_profiles: " + message, file=sys.stderr)
    sys.exit(2)


def read(path, what):
    """y, u1, omega sorted by y, and d_mean [mm] if the file names it."""
    if os.path.isdir(path):
        path = os.path.join(path, "profile.csv")
    if not os.path.isfile(path):
        fail("no %s profile '%s' (give the result folder or its profile.csv)" % (what, path))
    with open(path) as f:
        lines = f.read().splitlines()
    d_mean = None
    for line in lines:
        m = re.search(r"d_mean = ([0-9.eE+-]+) mm", line)
        if line.startswith("#") and m:
            d_mean = float(m.group(1))
    rows = list(csv.DictReader(line for line in lines if line and not line.startswith("#")))
    if len(rows) < 2:
        fail("'%s' holds fewer than two rows" % path)
    for name in ("y", "u1", "omega"):
        if name not in rows[0]:
            fail("'%s' has no column '%s' (columns: %s)" % (path, name, ",".join(rows[0])))
    try:
        data = sorted((float(r["y"]), float(r["u1"]), float(r["omega"])) for r in rows)
    except ValueError as e:
        fail("'%s': %s" % (path, e))
    y, u1, om = (list(c) for c in zip(*data))
    return y, u1, om, d_mean


def crossing(y, f, level):
    """The first y where f reaches level (linear between rows)."""
    for k in range(1, len(y)):
        if (f[k - 1] - level) * (f[k] - level) <= 0 and f[k] != f[k - 1]:
            return y[k - 1] + (level - f[k - 1]) / (f[k] - f[k - 1]) * (y[k] - y[k - 1])
    return None


def smooth(y, f, width):
    """Running mean of f over the rows within width/2 of each y."""
    out = []
    for yy in y:
        near = [ff for y2, ff in zip(y, f) if abs(y2 - yy) <= 0.5 * width + 1e-12]
        out.append(sum(near) / len(near))
    return out


def half_width(y, f):
    """Height over which |f| exceeds half its largest value [mm]."""
    peak = max(abs(v) for v in f)
    if peak == 0:
        return 0.0
    inside = [yy for yy, v in zip(y, f) if abs(v) > 0.5 * peak]
    return max(inside) - min(inside)


def shear_rate(y, u1):
    """du1/dy by central differences (one-sided at the ends)."""
    g = []
    for k in range(len(y)):
        a, b = max(0, k - 1), min(len(y) - 1, k + 1)
        g.append((u1[b] - u1[a]) / (y[b] - y[a]) if y[b] > y[a] else 0.0)
    return g


def band_u1(y, u1):
    """Height over which u1 goes from 10 % to 90 % of the top's [mm]."""
    top = u1[-1] - u1[0]
    if top == 0:
        return 0.0
    f = [(u - u1[0]) / top for u in u1]
    lo, hi = crossing(y, f, 0.1), crossing(y, f, 0.9)
    return hi - lo if lo is not None and hi is not None else 0.0


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dem", help="DEM result folder or its profile.csv")
    parser.add_argument("fe", help="FE result folder or its profile.csv")
    parser.add_argument("--d50", type=float, default=None,
                        help="mean grain diameter [mm] (default: the DEM profile's d_mean)")
    parser.add_argument("--window", type=float, default=3.0,
                        help="running mean over this many diameters before the band "
                             "measures (default 3)")
    parser.add_argument("--output", default="dem_fe_profiles.png", help="PNG to write")
    args = parser.parse_args()
    dem = read(args.dem, "DEM")
    fe = read(args.fe, "FE")
    d = args.d50 if args.d50 else dem[3]
    if not d or d <= 0:
        fail("no grain diameter: the DEM profile names no d_mean, give --d50 [mm]")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 6), sharey=True)
    for (y, u1, om, _), what, style in ((dem, "DEM", "o-"), (fe, "FE", "-")):
        h = y[-1] - y[0]
        top = u1[-1] - u1[0]
        if h <= 0 or top == 0:
            fail("the %s profile has no height or no displacement of its top" % what)
        eta = [(yy - y[0]) / h for yy in y]
        om_s, u1_s = smooth(y, om, args.window * d), smooth(y, u1, args.window * d)
        w_om = half_width(y, om_s) / d
        w_rate = half_width(y, shear_rate(y, u1_s)) / d
        w_u = band_u1(y, u1) / d
        a.plot(om, eta, style, lw=1.6, ms=3,
               label="%s: band (|omega| > half its peak) %.1f d" % (what, w_om))
        if what == "DEM":
            a.plot(om_s, eta, "--", lw=1.2, label="DEM, mean over %g d" % args.window)
        b.plot([(u - u1[0]) / top for u in u1], eta, style, lw=1.6, ms=3,
               label="%s: shear rate band %.1f d, 10-90 %% of U over %.1f d"
               % (what, w_rate, w_u))
        print("%s: H = %.4g mm = %.1f d, U = %.4g mm, largest |omega| %.4g rad, band "
              "(%g d mean): omega %.2f d, shear rate %.2f d, u1 10-90 %% %.2f d (d = %.4g mm)"
              % (what, h, h / d, top, max(abs(o) for o in om), args.window, w_om, w_rate,
                 w_u, d))
    a.set_xlabel("rotation omega [rad]")
    a.set_ylabel("y / H")
    b.set_xlabel("u1 / U")
    for ax in (a, b):
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize=8)
    fig.suptitle("periodic shear: DEM and FE profiles across the layer (d = %.3g mm)" % d)
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print("wrote", args.output)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Overlay the profiles (profile.csv: y,u1,u2,omega) of several runs, e.g. the
periodic shear of Fig. 6.15 for several internal lengths.

    /usr/bin/python3 scripts/plot_profiles.py results/periodic_l0.2 results/periodic_l0.5 \\
        --labels "l = 0.2 mm" "l = 0.5 mm" --output periodic_profiles.png

Each argument is a result folder (its profile.csv is read) or a profile CSV.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_profile(path):
    if os.path.isdir(path):
        path = os.path.join(path, "profile.csv")
    if not os.path.isfile(path):
        sys.exit("plot_profiles: no profile file '%s' (periodic shear writes profile.csv)" % path)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit("plot_profiles: '%s' holds no rows" % path)
    for name in ("u1", "omega"):
        if name not in rows[0]:
            sys.exit("plot_profiles: '%s' has no column '%s'" % (path, name))
    coord = "y" if "y" in rows[0] else "x"
    try:
        return [[float(r[coord]) for r in rows], [float(r["u1"]) for r in rows],
                [float(r["omega"]) for r in rows]]
    except ValueError as e:
        sys.exit("plot_profiles: '%s': %s" % (path, e))


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="result folders or profile CSV files")
    parser.add_argument("--labels", nargs="*", help="one label per run")
    parser.add_argument("--output", default="profiles.png", help="PNG to write")
    args = parser.parse_args()
    if args.labels and len(args.labels) != len(args.runs):
        sys.exit("plot_profiles: %d labels for %d runs" % (len(args.labels), len(args.runs)))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 6), sharey=True)
    for k, run in enumerate(args.runs):
        y, u1, omega = read_profile(run)
        label = args.labels[k] if args.labels else run
        a.plot(omega, y, lw=1.8, label=label)
        b.plot(u1, y, lw=1.8, label=label)
    a.set_xlabel("Cosserat rotation omega [rad]")
    a.set_ylabel("y [mm]")
    b.set_xlabel("horizontal displacement u1 [mm]")
    for ax in (a, b):
        ax.grid(True, alpha=0.4)
    a.legend(fontsize=9)
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print("plot_profiles: wrote", args.output)


if __name__ == "__main__":
    main()

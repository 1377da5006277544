#!/usr/bin/python3
"""Run cosserat for a list of --set variants, analyse each band, tabulate width and inclination.

    /usr/bin/python3 scripts/band_sweep.py parameters/biaxial.prm \\
        --vary "Material normal/Internal length+Material soft/Internal length=0.5,1,2,4" \\
        --out results/sweep_l --nice 10

    /usr/bin/python3 scripts/band_sweep.py parameters/biaxial.prm \\
        --vary "Material normal/Internal length+Material soft/Internal length=1,2" \\
        --vary "Biaxial test/Mesh size=0.5,0.25" --out results/sweep_h --mpirun 2

Each --vary "ENTRY[+ENTRY...]=v1,v2,..." is one parameter axis; entries joined
by '+' take the same value (the internal length of both materials, say). The
variants are the product of the axes (default) or, with --zip, the i-th value
of every axis together. Every variant runs

    [nice -n N] [mpirun -np N] cosserat FILE.prm --set ENTRY=v ... --set "Output/Directory=OUT/NAME"

into its own folder OUT/NAME (NAME from the entries' last parts and values),
with the terminal output in OUT/NAME/run.log. A folder whose sweep_status
file records a finished run (exit 0, or 3: stopped early after writing the
last converged step) with the same command is not run again unless --rerun.
Then scripts/band_analysis.py analyses each result (OUT/NAME/bands.csv,
bands.png), and the sweep writes

    OUT/sweep.csv             one row per variant: l, h, band count, width, inclination, ...
    OUT/width_vs_l.png        width against l per mesh size with the least-squares line
                              (slope and intercept in the legend and on stdout)
    OUT/mesh_dependence.png   width and inclination against h for every l run at several h
    OUT/inclination_vs_l.png  inclination against l with the Coulomb, Roscoe and Arthur values

l and h are read from each run's used_parameters.prm (--l-entry, --h-entry).
"""
import argparse
import csv
import itertools
import os
import shlex
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import band_analysis  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


class SweepError(Exception):
    pass


def parse_vary(text):
    if "=" not in text:
        raise SweepError("--vary '%s': expected ENTRY[+ENTRY...]=v1,v2,..." % text)
    keys, values = text.split("=", 1)
    keys = [k.strip() for k in keys.split("+") if k.strip()]
    values = [v.strip() for v in values.split(",") if v.strip()]
    if not keys or not values:
        raise SweepError("--vary '%s': no entry or no values" % text)
    for k in keys:
        if "/" not in k:
            raise SweepError("--vary '%s': '%s' is not of the form Subsection/Entry" % (text, k))
    return keys, values


def variants(axes, zipped):
    if zipped:
        n = {len(v) for _, v in axes}
        if len(n) != 1:
            raise SweepError("--zip needs the same number of values on every --vary")
        combos = list(zip(*[v for _, v in axes]))
    else:
        combos = list(itertools.product(*[v for _, v in axes]))
    out = []
    for combo in combos:
        sets, name, label = [], [], []
        for (keys, _), value in zip(axes, combo):
            for k in keys:
                sets.append((k, value))
            name.append("%s_%s" % (keys[0].split("/")[-1].replace(" ", "_"), value))
            label.append("%s=%s" % (keys[0].split("/")[-1], value))
        out.append(("__".join(name), sets, ", ".join(label)))
    return out


def least_squares(x, y):
    """Straight line y = slope x + intercept by least squares: (slope, intercept, r2)."""
    x = [float(v) for v in x]
    y = [float(v) for v in y]
    n = len(x)
    if n < 2:
        raise ValueError("a line needs at least two points")
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    if sxx == 0:
        raise ValueError("all x equal")
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    slope = sxy / sxx
    intercept = my - slope * mx
    syy = sum((b - my) ** 2 for b in y)
    ss_res = sum((b - slope * a - intercept) ** 2 for a, b in zip(x, y))
    r2 = 1 - ss_res / syy if syy > 0 else 1.0
    return slope, intercept, r2


def read_status(folder):
    path = os.path.join(folder, "sweep_status")
    if not os.path.isfile(path):
        return None, None
    with open(path) as f:
        lines = f.read().splitlines()
    try:
        return int(lines[0].split()[1]), lines[1] if len(lines) > 1 else ""
    except (IndexError, ValueError):
        return None, None


def run_variant(cmd, folder, env):
    # cosserat refuses a folder that holds files of no earlier run, and
    # replaces an earlier run only with --overwrite: the log is kept beside the
    # folder during the run and moved into it afterwards
    recorded = cmd
    if os.path.isfile(os.path.join(folder, "run_info.txt")):
        cmd = cmd + ["--overwrite"]
    os.makedirs(os.path.dirname(os.path.abspath(folder)), exist_ok=True)
    log = folder.rstrip("/") + ".run.log"
    start = time.time()
    with open(log, "w") as f:
        proc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=env)
    elapsed = time.time() - start
    os.makedirs(folder, exist_ok=True)
    os.replace(log, os.path.join(folder, "run.log"))
    with open(os.path.join(folder, "sweep_status"), "w") as f:
        f.write("exit %d\n%s\nwall %.1f s\n" % (proc.returncode, " ".join(shlex.quote(c) for c in recorded), elapsed))
    return proc.returncode, elapsed


def analyse(folder, args):
    pvd = os.path.join(folder, "solution.pvd")
    profile = os.path.join(folder, "profile.csv")
    target = pvd if os.path.exists(pvd) else profile
    cmd = [sys.executable, os.path.join(HERE, "band_analysis.py"), target, "--field", args.field,
           "--step", str(args.step), "--csv", os.path.join(folder, "bands.csv")]
    if target == pvd:
        cmd += ["--png", os.path.join(folder, "bands.png")]
    cmd += shlex.split(args.analysis_options or "")
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    with open(os.path.join(folder, "band_analysis.log"), "w") as f:
        f.write(proc.stdout + proc.stderr)
    if proc.returncode != 0:
        return None, (proc.stderr.strip().splitlines() or ["band_analysis failed"])[-1]
    with open(os.path.join(folder, "bands.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    return rows, None


def prm_value(folder, entry):
    prm = os.path.join(folder, "used_parameters.prm")
    if not os.path.isfile(prm):
        return None
    value = band_analysis.read_prm(prm).get(entry)
    try:
        return float(value) if value is not None else None
    except ValueError:
        return None


def angles(folder, material):
    prm = os.path.join(folder, "used_parameters.prm")
    return band_analysis.angles_from_prm(prm, material) if os.path.isfile(prm) else None


def fits_by_h(rows):
    """Least-squares width(l) for every mesh size with at least two l."""
    groups = {}
    for r in rows:
        if r["width_mm"] is not None and r["l"] is not None:
            groups.setdefault(r["h"], []).append(r)
    fits = {}
    for h, g in groups.items():
        ls = sorted({r["l"] for r in g})
        if len(ls) >= 2:
            fits[h] = least_squares([r["l"] for r in g], [r["width_mm"] for r in g])
    return fits


def plots(rows, fits, out, theory):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    done = [r for r in rows if r["width_mm"] is not None and r["l"] is not None]
    written = []
    if not done:
        return written
    hs = sorted({r["h"] for r in done}, key=lambda v: (v is None, v))
    markers = "osd^v<>"
    fig, ax = plt.subplots(figsize=(5, 4))
    for i, h in enumerate(hs):
        g = sorted([r for r in done if r["h"] == h], key=lambda r: r["l"])
        ax.plot([r["l"] for r in g], [r["width_mm"] for r in g], markers[i % len(markers)],
                label="h = %s mm" % ("?" if h is None else "%g" % h))
        if h in fits:
            s, c, r2 = fits[h]
            xs = [0, max(r["l"] for r in g) * 1.05]
            ax.plot(xs, [s * x + c for x in xs], "-", lw=0.8, color=ax.lines[-1].get_color(),
                    label="fit: w = %.3g l %+.3g mm (R² %.3f)" % (s, c, r2))
    ax.set_xlabel("internal length l [mm]")
    ax.set_ylabel("band width (FWHM) [mm]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.savefig(os.path.join(out, "width_vs_l.png"), dpi=120, bbox_inches="tight")
    plt.close(fig)
    written.append(os.path.join(out, "width_vs_l.png"))
    by_l = {}
    for r in done:
        by_l.setdefault(r["l"], []).append(r)
    multi = {l: sorted(g, key=lambda r: r["h"]) for l, g in by_l.items() if len({r["h"] for r in g}) >= 2}
    if multi:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(8, 3.5))
        for l, g in sorted(multi.items()):
            a1.plot([r["h"] for r in g], [r["width_mm"] for r in g], "o-", label="l = %g mm" % l)
            a2.plot([r["h"] for r in g], [r["inclination_deg"] for r in g], "o-", label="l = %g mm" % l)
        for a, lab in ((a1, "band width (FWHM) [mm]"), (a2, "|inclination| [deg]")):
            a.set_xlabel("mesh size h [mm]")
            a.set_ylabel(lab)
            a.grid(alpha=0.3)
            a.legend(fontsize=7)
        a1.set_ylim(bottom=0)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "mesh_dependence.png"), dpi=120, bbox_inches="tight")
        plt.close(fig)
        written.append(os.path.join(out, "mesh_dependence.png"))
    fig, ax = plt.subplots(figsize=(5, 4))
    for i, h in enumerate(hs):
        g = sorted([r for r in done if r["h"] == h], key=lambda r: r["l"])
        ax.plot([r["l"] for r in g], [r["inclination_deg"] for r in g], markers[i % len(markers)] + "-",
                label="h = %s mm" % ("?" if h is None else "%g" % h))
    if theory:
        phi, psi = theory
        for value, name, style in ((45 + phi / 2, "Coulomb", "--"), (45 + psi / 2, "Roscoe", ":"),
                                   (45 + (phi + psi) / 4, "Arthur", "-.")):
            ax.axhline(value, color="k", ls=style, lw=0.8, label="%s %.2f°" % (name, value))
    ax.set_xlabel("internal length l [mm]")
    ax.set_ylabel("|inclination| to the horizontal [deg]")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.savefig(os.path.join(out, "inclination_vs_l.png"), dpi=120, bbox_inches="tight")
    plt.close(fig)
    written.append(os.path.join(out, "inclination_vs_l.png"))
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="Definitions: docs/band_analysis.md")
    parser.add_argument("prm", help="parameter file (e.g. parameters/biaxial.prm)")
    parser.add_argument("--vary", action="append", default=[], metavar="ENTRY[+ENTRY]=v1,v2,...",
                        help="one parameter axis (repeatable)")
    parser.add_argument("--zip", action="store_true", help="pair the axes' values instead of their product")
    parser.add_argument("--set", action="append", default=[], metavar="ENTRY=VALUE",
                        help="a --set passed to every run")
    parser.add_argument("--out", default="results/sweep", help="folder of the runs (default results/sweep)")
    parser.add_argument("--cosserat", default=os.environ.get("COSSERAT", os.path.join(ROOT, "build", "apps",
                                                                                     "cosserat")),
                        help="the cosserat program (default: $COSSERAT or build/apps/cosserat)")
    parser.add_argument("--mpirun", type=int, metavar="N", help="run with mpirun -np N")
    parser.add_argument("--nice", type=int, metavar="N", help="run with nice -n N")
    parser.add_argument("--rerun", action="store_true", help="run again even when a finished result exists")
    parser.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    parser.add_argument("--analyse-only", action="store_true",
                        help="run nothing; analyse and tabulate what the folders hold (also unfinished runs)")
    parser.add_argument("--field", default="omega", help="field of the band analysis (default omega)")
    parser.add_argument("--step", type=int, default=-1, help="step (.pvd index) to analyse (default: last)")
    parser.add_argument("--analysis-options", help="further options of band_analysis.py, e.g. --analysis-options=--deformed")
    parser.add_argument("--l-entry", default="Material normal/Internal length",
                        help="entry of used_parameters.prm that is l (default: Material normal/Internal length)")
    parser.add_argument("--h-entry", default="Biaxial test/Mesh size",
                        help="entry of used_parameters.prm that is h (default: Biaxial test/Mesh size)")
    parser.add_argument("--material", default="Material normal", help="section with the friction/dilatancy angles")
    args = parser.parse_args(argv)
    try:
        return sweep(args)
    except SweepError as e:
        print("band_sweep: error: %s" % e, file=sys.stderr)
        return 2


def sweep(args):
    if not os.path.isfile(args.prm):
        raise SweepError("parameter file not found: %s" % args.prm)
    if not args.vary:
        raise SweepError("give at least one --vary")
    axes = [parse_vary(v) for v in args.vary]
    vs = variants(axes, args.zip)
    if not args.dry_run and not args.analyse_only and not (os.path.isfile(args.cosserat) and os.access(args.cosserat, os.X_OK)):
        raise SweepError("cosserat program not found or not executable: %s (use --cosserat)" % args.cosserat)
    for s in args.set:
        if "=" not in s:
            raise SweepError("--set '%s': expected Subsection/Entry=value" % s)
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    env = dict(os.environ)
    if args.mpirun and hasattr(os, "geteuid") and os.geteuid() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    rows = []
    print("band_sweep: %d variants of %s into %s" % (len(vs), args.prm, out), flush=True)
    for i, (name, sets, label) in enumerate(vs, 1):
        folder = os.path.join(out, name)
        cmd = []
        if args.nice is not None:
            cmd += ["nice", "-n", str(args.nice)]
        if args.mpirun:
            cmd += ["mpirun", "-np", str(args.mpirun)]
        cmd += [args.cosserat, os.path.abspath(args.prm)]
        for s in args.set:
            cmd += ["--set", s]
        for k, v in sets:
            cmd += ["--set", "%s=%s" % (k, v)]
        cmd += ["--set", "Output/Directory=%s" % folder]
        line = " ".join(shlex.quote(c) for c in cmd)
        if args.dry_run:
            print("[%d/%d] %s\n    %s" % (i, len(vs), label, line), flush=True)
            continue
        status, old_cmd = read_status(folder)
        if args.analyse_only:
            print("[%d/%d] %s: %s" % (i, len(vs), label, "exit %d" % status if status is not None
                                      else "no sweep_status (unfinished or not run)"), flush=True)
        elif status in (0, 3) and old_cmd == line and not args.rerun and \
                os.path.exists(os.path.join(folder, "solution.pvd")):
            print("[%d/%d] %s: finished result in %s (exit %d), not run again" % (i, len(vs), label, folder, status),
                  flush=True)
        else:
            print("[%d/%d] %s: running (log %s)" % (i, len(vs), label, os.path.join(folder, "run.log")), flush=True)
            status, elapsed = run_variant(cmd, folder, env)
            print("        exit %d after %.0f s" % (status, elapsed), flush=True)
        row = {"variant": name, "folder": folder, "status": status, "l": prm_value(folder, args.l_entry),
               "h": prm_value(folder, args.h_entry), "bands": 0, "width_mm": None, "inclination_deg": None,
               "centre_x": None, "centre_y": None, "width_q25_mm": None, "width_q75_mm": None, "sign": None,
               "note": ""}
        for k, v in sets:
            row[k] = v
        if status is not None and status not in (0, 3):
            row["note"] = "cosserat exit %d" % status
        elif not (os.path.exists(os.path.join(folder, "solution.pvd"))
                  or os.path.exists(os.path.join(folder, "profile.csv"))):
            row["note"] = "no solution.pvd"
        else:
            bands, err = analyse(folder, args)
            if bands is None:
                row["note"] = err
                print("        analysis: %s" % err, flush=True)
            else:
                if status is None:
                    row["note"] = "unfinished run (no sweep_status): its last written step"
                b = bands[0]
                row.update({"bands": len(bands), "width_mm": float(b["width_mm"]),
                            "inclination_deg": abs(float(b["inclination_deg"])), "centre_x": float(b["centre_x"]),
                            "centre_y": float(b["centre_y"]), "width_q25_mm": float(b["width_q25_mm"]),
                            "width_q75_mm": float(b["width_q75_mm"]), "sign": int(b["sign"])})
                print("        analysis: %d band(s); band 1: width %.3f mm, |inclination| %.2f deg"
                      % (len(bands), row["width_mm"], row["inclination_deg"]), flush=True)
        rows.append(row)
    if args.dry_run:
        return 0
    keys = sorted({k for _, sets, _ in vs for k, _ in sets})
    columns = ["variant", "l", "h"] + keys + ["status", "bands", "width_mm", "width_q25_mm", "width_q75_mm",
                                               "inclination_deg", "centre_x", "centre_y", "sign", "note", "folder"]
    table = os.path.join(out, "sweep.csv")
    with open(table, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow(["" if r.get(c) is None else ("%.6g" % r[c] if isinstance(r.get(c), float) else r.get(c))
                        for c in columns])
    print("band_sweep: wrote %s" % table)
    fits = fits_by_h(rows)
    for h, (s, c, r2) in sorted(fits.items(), key=lambda kv: (kv[0] is None, kv[0])):
        print("band_sweep: h = %s mm: width = %.4g l %+.4g mm (least squares over %d runs, R² = %.4f)"
              % ("?" if h is None else "%g" % h, s, c, sum(1 for r in rows if r["h"] == h and r["width_mm"]
                                                          is not None), r2))
    theory = None
    for r in rows:
        theory = angles(r["folder"], args.material)
        if theory:
            break
    if theory:
        phi, psi = theory
        print("band_sweep: phi = %g, psi = %g deg: Coulomb %.2f, Roscoe %.2f, Arthur %.2f deg"
              % (phi, psi, 45 + phi / 2, 45 + psi / 2, 45 + (phi + psi) / 4))
    for p in plots(rows, fits, out, theory):
        print("band_sweep: wrote %s" % p)
    failed = [r for r in rows if r["width_mm"] is None]
    if failed:
        print("band_sweep: %d of %d variants without a band: %s"
              % (len(failed), len(rows), "; ".join("%s (%s)" % (r["variant"], r["note"]) for r in failed)))
    return 0 if not failed else 1


if __name__ == "__main__":
    sys.exit(main())

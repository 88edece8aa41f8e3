#!/usr/bin/python3
"""Error against CPU time over a ladder of resolutions: the Pareto chart of lbm_drum, with
finite-volume runs on the same axes.

  speed_vs_error.py CASE.toml --ladder 32,48,64,96,128 [--float 64,128] --out DIR
        [--reference RUN] [--fv FV_CASE ...] [--fv-reference FV_CASE] [--threads N] [--set k=v]...
  speed_vs_error.py cases/validation/incline.toml --exact bagnold --ladder 5,10,20,40 --out DIR

Drum mode: runs lbm_drum on CASE.toml at every numerics.cells_across of the ladder (double, and
float for --float), into DIR/runs/ (a run already there with status ok and the same command is
reused). Every run, and every FV case given, is measured by drum_metrics.py (mean over the last
quarter revolution). Errors against the reference (the finest double run, or --reference: an
lbm_drum output or an FV case):
  angle    |angle - angle_ref| (degrees)
  layer    |layer - layer_ref| / layer_ref
  profile  RMS over the reference's profile depths of (u - u_ref) along the surface, over the
           reference's surface speed (the last snapshots)
FV cases are placed twice when --fv-reference is given: against the same reference as lbm_drum
(the model difference, which no resolution removes) and against their own finest run (their
discretisation error, which is what a resolution ladder buys). For every FV point the table gives
the CPU time lbm_drum needs for the same error (interpolated log-log along its ladder) and the
ratio. Times are CPU seconds of single-threaded runs (the time on a core of its own, whatever else
shared the machine): lbm_drum's measured here (its summary.json wall_s is also recorded),
interFoam's from run_info.json (its ExecutionTime).

Exact mode (--exact bagnold, the incline case): the error of the surface velocity against the
exact Bagnold profile u_s = (2/3) (I/d) sqrt(phi g cos(theta)) h^1.5,
I = I0 (tan(theta) - mu_s) / (mu_m - tan(theta)), per resolution, against CPU time.

Writes DIR/speed_vs_error.json, DIR/speed_vs_error.png and DIR/speed_vs_error.md."""
import argparse
import json
import math
import os
import resource
import shlex
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import compare  # noqa: E402
import drum_metrics  # noqa: E402
from drumpost import case as drum_case  # noqa: E402

ROOT = os.path.normpath(os.path.join(HERE, ".."))
EXE = os.environ.get("LBM_DRUM", os.path.join(ROOT, "build", "apps", "lbm_drum"))
FLOAT_DRIFT_MAX = 1e-6  # numerics.mass_drift_max of the float runs (the "auto" default's float bound)
ERRORS = (("angle", "angle error (deg)"), ("layer", "layer thickness error (relative)"),
          ("profile", "velocity profile error (RMS / u_surface)"))


def run_lbm(case, n, precision, out, threads, sets, rerun, slab_cells=None, radius=None):
    cmd = [EXE, case, "--out", out, "--overwrite", "--quiet", "--threads", str(threads),
           "--set", f"numerics.cells_across={n}", "--set", f"numerics.precision=\"{precision}\""]
    if precision == "float" and not any(x.startswith("numerics.mass_drift_max=") for x in sets):
        # float rounds the mass of every cell at every step: its drift over 1e5-1e6 steps is 1e-8 to
        # 1e-7, past the default stop of 1e-8 (a double bound); 1e-6 is still a sound float bound.
        cmd += ["--set", f"numerics.mass_drift_max={FLOAT_DRIFT_MAX}"]
    if slab_cells:  # an axially periodic drum kept the same number of cells thick at every resolution
        cmd += ["--set", f"drum.length={slab_cells * 2 * radius / n:.12g}"]
    for s in sets:
        cmd += ["--set", s]
    stamp = os.path.join(out, "speed_vs_error.json")
    if not rerun and os.path.isfile(stamp) and os.path.isfile(os.path.join(out, "summary.json")):
        with open(stamp) as f:
            same = json.load(f).get("command") == shlex.join(cmd)
        with open(os.path.join(out, "summary.json")) as f:
            if same and json.load(f)["status"] == "ok":
                return out
    print(f"speed_vs_error: {shlex.join(cmd)}", flush=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(cmd, env=dict(os.environ, OMP_NUM_THREADS=str(threads)), capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        print(r.stdout[-3000:] + r.stderr[-3000:], file=sys.stderr)
        raise SystemExit(f"lbm_drum failed (exit {r.returncode}) at {n} cells across, {precision}")
    # The CPU time of the run (user + system): with one thread, the time on a core of its own,
    # whatever else shared the machine.
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(stamp, "w") as f:
        json.dump({"command": shlex.join(cmd), "cpu_s": cpu}, f)
    return out


def figures(path):
    m = drum_metrics.metrics(path, window=True)
    c = compare.cost(path)
    w = m["window"] or {}

    def mean(k):
        return w[k]["mean"] if w.get(k) else m[k]
    t = c["cpu_s"] if c["cpu_s"] is not None else c["wall_s"]
    return {"path": os.path.abspath(path), "label": compare.label_of(path), "angle": mean("repose_angle_deg"),
            "layer": mean("flowing_layer_m"), "surface_velocity": mean("surface_velocity_max_m_s"),
            "profile": m["profile"], "time_s": t, "wall_s": c["wall_s"], "cells": c["cells"],
            "solver": c["solver"], "cells_across": m["cells_across_section"]}


def errors(f, ref):
    e = {"angle": None, "layer": None, "profile": None}
    if f["angle"] is not None and ref["angle"] is not None:
        e["angle"] = abs(f["angle"] - ref["angle"])
    if f["layer"] and ref["layer"]:
        e["layer"] = abs(f["layer"] - ref["layer"]) / ref["layer"]
    d0, u0 = np.array(ref["profile"]["depth_m"]), np.array(ref["profile"]["u_parallel_m_s"])
    d1, u1 = np.array(f["profile"]["depth_m"]), np.array(f["profile"]["u_parallel_m_s"])
    if len(d0) > 2 and len(d1) > 2:
        keep = d0 <= d1.max()
        if keep.sum() > 2:
            diff = np.interp(d0[keep], d1, u1) - u0[keep]
            e["profile"] = float(np.sqrt(np.mean(diff ** 2)) / max(abs(u0).max(), 1e-12))
    return e


def time_for(points, key, level):
    """lbm_drum's CPU time for an error `level`: log-log interpolation along its Pareto front."""
    pts = sorted((p["time_s"], p["errors"][key]) for p in points if p["errors"][key] is not None and p["errors"][key] > 0)
    front, best = [], math.inf
    for t, e in pts:
        if e < best:
            front.append((t, e))
            best = e
    if not front:
        return None
    if level >= front[0][1]:
        return front[0][0]
    for (t0, e0), (t1, e1) in zip(front, front[1:]):
        if e1 <= level <= e0:
            a = (math.log(level) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + a * (math.log(t1) - math.log(t0)))
    return None  # below the finest error of the ladder


def bagnold(case_path, sets):
    """The exact Bagnold surface velocity of an incline case, m/s."""
    c = drum_case.load(case_path, sets)
    m, th = c["material"], math.radians(float(c["scene"]["incline_deg"]))
    I = m["I0"] * (math.tan(th) - m["mu_s"]) / (m["mu_m"] - math.tan(th))
    return (2 / 3) * (I / m["d"]) * math.sqrt(m["phi"] * c["scene"]["gravity"] * math.cos(th)) * c["scene"]["depth"] ** 1.5


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case")
    p.add_argument("--ladder", required=True, help="cells_across values, comma-separated")
    p.add_argument("--float", default="", help="cells_across values also run in float")
    p.add_argument("--out", required=True)
    p.add_argument("--reference", default=None, help="an lbm_drum output or FV case (default: the finest double run)")
    p.add_argument("--fv", nargs="*", default=[], help="FV cases (fv/make_case.py + fv/run.sh) on the same axes")
    p.add_argument("--fv-reference", default=None, help="the FV runs' own finest case (their discretisation error)")
    p.add_argument("--exact", choices=("bagnold",), default=None)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--set", action="append", default=[])
    p.add_argument("--rerun", action="store_true")
    p.add_argument("--slab-cells", type=int, default=None,
                   help="periodic drum: drum.length = this many cells at every resolution (default: the case's length)")
    a = p.parse_args()
    ladder = [int(x) for x in a.ladder.split(",") if x]
    floats = [int(x) for x in a.float.split(",") if x]
    os.makedirs(os.path.join(a.out, "runs"), exist_ok=True)
    name = os.path.splitext(os.path.basename(a.case))[0]
    jobs = [(n, "double") for n in ladder] + [(n, "float") for n in floats]
    try:
        resolved = drum_case.load(a.case, a.set)
    except drum_case.CaseError as e:
        print(f"speed_vs_error.py: {e}", file=sys.stderr)
        sys.exit(2)
    radius = float(resolved["drum"]["radius"])
    runs = {}
    for n, prec in jobs:
        runs[(n, prec)] = run_lbm(a.case, n, prec, os.path.join(a.out, "runs", f"{name}_{n}_{prec}"), a.threads, a.set,
                                  a.rerun, a.slab_cells, radius)
    result = {"case": os.path.abspath(a.case), "sets": a.set, "threads": a.threads, "mode": a.exact or "drum"}

    if a.exact == "bagnold":
        exact = bagnold(a.case, a.set)
        pts = []
        for (n, prec), d in runs.items():
            with open(os.path.join(d, "summary.json")) as f:
                s = json.load(f)
            cpu = s["wall_s"]
            if os.path.isfile(os.path.join(d, "speed_vs_error.json")):
                with open(os.path.join(d, "speed_vs_error.json")) as f:
                    cpu = json.load(f).get("cpu_s", cpu)
            pts.append({"cells_across": n, "precision": prec, "wall_s": s["wall_s"], "cpu_s": cpu, "steps": s["steps"],
                        "surface_velocity_m_s": s["surface_velocity_m_s"],
                        "error": abs(s["surface_velocity_m_s"] - exact) / exact})
        result.update({"exact_surface_velocity_m_s": exact, "points": pts})
        dbl = sorted((q for q in pts if q["precision"] == "double"), key=lambda q: q["cells_across"])
        orders = [math.log(q0["error"] / q1["error"]) / math.log(q1["cells_across"] / q0["cells_across"])
                  for q0, q1 in zip(dbl, dbl[1:]) if q0["error"] > 0 and q1["error"] > 0]
        result["observed_orders"] = orders
        fig, ax = plt.subplots(figsize=(5.6, 4.2))
        for prec, mk in (("double", "o-"), ("float", "s--")):
            q = sorted((x for x in pts if x["precision"] == prec), key=lambda x: x["cells_across"])
            if q:
                ax.loglog([x["cpu_s"] for x in q], [x["error"] for x in q], mk, label=f"lbm_drum {prec}")
                for x in q:
                    ax.annotate(str(x["cells_across"]), (x["cpu_s"], x["error"]), fontsize=7,
                                textcoords="offset points", xytext=(4, 4))
        ax.set_xlabel("CPU time (s), one core")
        ax.set_ylabel("surface velocity error against Bagnold (relative)")
        ax.set_title(f"{name}: error against CPU time (cells across the depth)", fontsize=9)
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "speed_vs_error.png"), dpi=110)
        md = [f"# {name}: error against CPU time", "", f"Exact surface velocity {exact:.5f} m/s (Bagnold).", "",
              "| cells across depth | precision | steps | CPU (s) | surface velocity (m/s) | error |",
              "| --- | --- | --- | --- | --- | --- |"]
        for x in sorted(pts, key=lambda x: (x["precision"], x["cells_across"])):
            md.append(f"| {x['cells_across']} | {x['precision']} | {x['steps']} | {x['cpu_s']:.1f} | "
                      f"{x['surface_velocity_m_s']:.5f} | {x['error']:.2e} |")
        md += ["", "Observed orders (double, between successive resolutions): " + ", ".join(f"{o:.2f}" for o in orders)]
    else:
        ref_path = a.reference or runs[(max(ladder), "double")]
        ref = figures(ref_path)
        result["reference"] = ref["label"] + f" ({ref['path']})"
        pts = []
        for (n, prec), d in runs.items():
            f = figures(d)
            f.update({"precision": prec, "cells_across": n, "errors": errors(f, ref)})
            f["is_reference"] = os.path.abspath(d) == os.path.abspath(ref_path)
            pts.append(f)
        fvref = figures(a.fv_reference) if a.fv_reference else None
        fvs = []
        for d in a.fv:
            f = figures(d)
            f["errors"] = errors(f, ref)
            if fvref is not None and os.path.abspath(d) != fvref["path"]:
                f["errors_own"] = errors(f, fvref)
            fvs.append(f)
        lbm_pts = [q for q in pts if q["precision"] == "double" and not q["is_reference"]]
        for f in fvs:
            for key in ("errors", "errors_own"):
                if key not in f:
                    continue
                f[key + "_lbm_time"] = {}
                for e, _ in ERRORS:
                    lvl = f[key][e]
                    t = time_for(lbm_pts, e, lvl) if lvl else None
                    f[key + "_lbm_time"][e] = {"lbm_s": t, "fv_s": f["time_s"],
                                               "ratio": (f["time_s"] / t) if t else None}
        result.update({"points": pts, "fv": fvs})
        fig, axes = plt.subplots(1, 3, figsize=(14.5, 5.4))
        for ax, (e, lab) in zip(axes, ERRORS):
            for prec, mk in (("double", "o-"), ("float", "s--")):
                q = sorted((x for x in pts if x["precision"] == prec and not x["is_reference"]
                            and x["errors"][e]), key=lambda x: x["time_s"])
                if q:
                    ax.loglog([x["time_s"] for x in q], [x["errors"][e] for x in q], mk, label=f"lbm_drum {prec}")
                    for x in q:
                        ax.annotate(str(x["cells_across"]), (x["time_s"], x["errors"][e]), fontsize=7,
                                    textcoords="offset points", xytext=(4, 3))
            for f in fvs:
                if f["errors"][e]:
                    ax.loglog([f["time_s"]], [f["errors"][e]], "x", ms=8, mew=2,
                              label=f"{f['label']} vs the lbm_drum reference")
                if f.get("errors_own") and f["errors_own"][e]:
                    ax.loglog([f["time_s"]], [f["errors_own"][e]], "^", ms=7,
                              label=f"{f['label']} vs its own finest")
            ax.set_xlabel("CPU time (s), one core per run")
            ax.set_ylabel(lab)
            ax.grid(True, which="both", lw=0.3)
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7)
        fig.suptitle(f"{name}: error against CPU time (reference: {ref['label']})", fontsize=9)
        fig.tight_layout(rect=(0, 0.04 + 0.035 * math.ceil(len(labels) / 3), 1, 1))
        fig.savefig(os.path.join(a.out, "speed_vs_error.png"), dpi=110)
        md = [f"# {name}: error against CPU time", "", f"Reference: {result['reference']}.", "",
              "| run | cells | CPU (s) | angle (deg) | layer (mm) | angle error (deg) | layer error | profile error |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]

        def r(x, f):
            return "n/a" if x is None else f.format(x)
        for x in sorted(pts, key=lambda x: (x["precision"], x["cells_across"])) + fvs:
            lab = x["label"] + (" (reference)" if x.get("is_reference") else "")
            er = x["errors"]
            md.append(f"| {lab} | {x['cells']} | {r(x['time_s'], '{:.1f}')} | {r(x['angle'], '{:.2f}')} | "
                      f"{r(x['layer'] and x['layer'] * 1e3, '{:.1f}')} | {r(er['angle'], '{:.3f}')} | "
                      f"{r(er['layer'], '{:.3f}')} | {r(er['profile'], '{:.3f}')} |")
            if x.get("errors_own"):
                eo = x["errors_own"]
                md.append(f"| {x['label']} against its own finest | | | | | {r(eo['angle'], '{:.3f}')} | "
                          f"{r(eo['layer'], '{:.3f}')} | {r(eo['profile'], '{:.3f}')} |")
        if fvs:
            md += ["", "lbm_drum's CPU time for the error of each FV run (log-log along its Pareto front; n/a: "
                   "below its finest; >=: its cheapest run is already closer, so the ratio is a lower bound), and "
                   "the ratio FV / lbm_drum:", "",
                   "| FV run | against | error | FV time (s) | lbm_drum time (s) | ratio |", "| --- | --- | --- | --- | --- | --- |"]
            cheapest = min(q["time_s"] for q in lbm_pts) if lbm_pts else None
            for f in fvs:
                for key, what in (("errors", "lbm_drum reference"), ("errors_own", "its own finest")):
                    if key + "_lbm_time" not in f:
                        continue
                    for e, _ in ERRORS:
                        t = f[key + "_lbm_time"][e]
                        bound = ">= " if t["lbm_s"] is not None and t["lbm_s"] == cheapest else ""
                        md.append(f"| {f['label']} | {what} | {e} {r(f[key][e], '{:.3g}')} | {r(t['fv_s'], '{:.0f}')} | "
                                  f"{r(t['lbm_s'], '{:.1f}')} | {bound}{r(t['ratio'], '{:.0f}')} |")
    drum_metrics.write_json(os.path.join(a.out, "speed_vs_error.json"), result)
    with open(os.path.join(a.out, "speed_vs_error.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""lbm_drum against finite-volume (OpenFOAM interFoam) runs of the same drum, one report:
compare.py LBM_OUT FV_CASE [FV_CASE ...] --out REPORT_DIR [--time T] [--labels L ...]

Every run is measured by the same code (drumpost/measure.py, drum_metrics.py), at its latest
snapshot or time folder (or the one nearest to T), and over its last quarter revolution (mean and
range). Written to REPORT_DIR:
  surfaces.png   the free surfaces (fill = 1/2 points) of all runs overlaid, with their fitted lines
  profiles.png   the velocity along the surface on the line through the axis, against depth
  fields.png     fill and speed of each run side by side (axially averaged cross-sections)
  report.json    every run's figures, differences from the first run (LBM_OUT), wall time, cells,
                 cell updates per second
  report.md      the same as tables
The cost of an lbm_drum run comes from its summary.json (wall_s, cells, steps, mflups), that of an
FV run from the run_info.json that fv/run.sh writes (wall time of interFoam, cells, time steps)."""
import argparse
import json
import math
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import drum_metrics  # noqa: E402
from drumpost import lbm_output  # noqa: E402

FIGS = (("repose_angle_deg", "angle (deg)", "{:.2f}"), ("flowing_layer_m", "layer (mm)", "{:.1f}"),
        ("surface_velocity_max_m_s", "surface velocity (m/s)", "{:.3f}"), ("flux_balance", "flux balance", "{:.2f}"))


def cost(path):
    """wall (and, where recorded, CPU) time, cells, cell updates and what they were measured on, for one run."""
    s = os.path.join(path, "summary.json")
    if lbm_output.is_output_dir(path) and os.path.isfile(s):
        with open(s) as f:
            j = json.load(f)
        active = j["mflups"] * 1e6 * j["wall_s"]
        return {"solver": "lbm_drum", "wall_s": j["wall_s"], "cells": j["cells"], "steps": j["steps"],
                "simulated_s": j["time_s"], "cell_updates_per_s": j["mlups"] * 1e6,
                "active_cell_updates_per_s": j["mflups"] * 1e6, "active_cell_updates": active,
                "threads": _threads(path), "status": j["status"], "cpu_s": _lbm_cpu(path)}
    r = os.path.join(path, "run_info.json")
    if os.path.isfile(r):
        with open(r) as f:
            j = json.load(f)
        return {"solver": "interFoam", "wall_s": j["wall_s"], "cells": j["cells"], "steps": j["time_steps"],
                "simulated_s": j["end_time_s"], "cell_updates_per_s": j["cell_updates_per_s"],
                "active_cell_updates_per_s": j["cell_updates_per_s"], "threads": j.get("threads", 1),
                "status": "ok", "cpu_s": j.get("cpu_s")}
    return {"solver": "unknown", "wall_s": None, "cells": None, "steps": None, "simulated_s": None,
            "cell_updates_per_s": None, "active_cell_updates_per_s": None, "threads": None, "status": None,
            "cpu_s": None}


def _lbm_cpu(path):
    """CPU seconds of an lbm_drum run that speed_vs_error.py made (it records them), else None."""
    try:
        with open(os.path.join(path, "speed_vs_error.json")) as f:
            return json.load(f).get("cpu_s")
    except (OSError, json.JSONDecodeError):
        return None


def _threads(path):
    try:
        with open(os.path.join(path, "run_info.toml"), "rb") as f:
            return tomllib.load(f).get("threads")
    except (OSError, tomllib.TOMLDecodeError):
        return None


def label_of(path, meta_label=None):
    if meta_label:
        return meta_label
    dj = os.path.join(path, "drum.json")
    base = os.path.basename(os.path.normpath(path))
    if os.path.isfile(dj):
        with open(dj) as f:
            j = json.load(f)
        return f"interFoam {j.get('variant', '')} ({j.get('mesh', '')}, {j.get('cells_across', '?')} across)"
    if lbm_output.is_output_dir(path):
        c = lbm_output.case(path)
        return f"lbm_drum ({c['numerics']['cells_across']} across, {c['numerics']['precision']})"
    return base


def fmt(v, f):
    return "n/a" if v is None else f.format(v)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("lbm")
    p.add_argument("fv", nargs="+")
    p.add_argument("--out", required=True)
    p.add_argument("--time", type=float, default=None)
    p.add_argument("--labels", nargs="*", default=None)
    p.add_argument("--title", default=None)
    a = p.parse_args()
    runs = [a.lbm] + a.fv
    for r in runs:
        if not os.path.isdir(r):
            print(f"compare.py: {r}: no such directory", file=sys.stderr)
            sys.exit(2)
    os.makedirs(a.out, exist_ok=True)
    rows, secs = [], []
    for k, r in enumerate(runs):
        try:
            m = drum_metrics.metrics(r, a.time, window=True)
            sec = drum_metrics.load(r, a.time)
        except SystemExit as e:
            print(f"compare.py: {e.code}", file=sys.stderr)
            sys.exit(2)
        m["label"] = label_of(r, a.labels[k] if a.labels and k < len(a.labels) else None)
        m["path"] = os.path.abspath(r)
        m["cost"] = cost(r)
        rows.append(m)
        secs.append(sec)
    ref = rows[0]
    for m in rows:
        m["difference_from_first"] = {}
        for key, _, _ in FIGS:
            w, w0 = m["window"], ref["window"]
            v = w[key]["mean"] if w and w.get(key) else m[key]
            v0 = w0[key]["mean"] if w0 and w0.get(key) else ref[key]
            m["difference_from_first"][key] = None if v is None or v0 is None else v - v0

    R = secs[0].radius
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    # ---- surfaces
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    th = np.linspace(0, 2 * math.pi, 400)
    ax.plot(R * np.cos(th), R * np.sin(th), "k-", lw=0.8)
    for k, m in enumerate(rows):
        c = colours[k % len(colours)]
        ax.plot(m["surface"]["x_m"], m["surface"]["y_m"], ".", ms=3, color=c,
                label=f"{m['label']}: {fmt(m['repose_angle_deg'], '{:.1f}')} deg")
        if m["repose_angle_deg"] is not None and m["profile"]["origin_m"]:
            o, t = m["profile"]["origin_m"], math.radians(m["repose_angle_deg"])
            s = np.linspace(-0.8 * R, 0.8 * R, 2)
            ax.plot(o[0] + s * math.cos(t), o[1] + s * math.sin(t), "-", color=c, lw=0.7)
            n = m["profile"]["normal"]
            ax.plot([0, o[0]], [0, o[1]], ":", color=c, lw=0.7)
            if m["flowing_layer_m"]:
                L = m["flowing_layer_m"]
                ax.plot([o[0], o[0] + L * n[0]], [o[1], o[1] + L * n[1]], "-", color=c, lw=2.5, alpha=0.6)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(a.title or "free surfaces (fill = 1/2) and the flowing layer on the axis line", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "surfaces.png"), dpi=110)
    plt.close(fig)
    # ---- profiles
    fig, ax = plt.subplots(figsize=(6.0, 4.4))
    for k, m in enumerate(rows):
        pr = m["profile"]
        if pr["depth_m"]:
            ax.plot(np.array(pr["u_parallel_m_s"]), 1e3 * np.array(pr["depth_m"]), "-", color=colours[k % len(colours)],
                    label=m["label"])
    if ref["axis_to_surface_m"] is not None:  # solid-body rotation on the first run's axis line
        d = np.linspace(0, R - ref["axis_to_surface_m"], 50)
        ax.plot(abs(ref["omega_rad_s"]) * (ref["axis_to_surface_m"] + d), 1e3 * d, "k--", lw=0.7,
                label="solid-body rotation, omega r")
    ax.axvline(0, color="k", lw=0.5)
    ax.invert_yaxis()
    ax.set_xlabel("velocity along the surface (m/s)")
    ax.set_ylabel("depth below the surface on the axis line (mm)")
    ax.legend(fontsize=7)
    ax.set_title("velocity profiles along the line through the axis", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "profiles.png"), dpi=110)
    plt.close(fig)
    # ---- fields
    n = len(runs)
    fig, axes = plt.subplots(2, n, figsize=(3.3 * n + 0.6, 6.4), squeeze=False)
    vmax = max(float(np.nanmax(np.where(s.fill > 0.05, np.hypot(*s.velocity()), 0))) for s in secs) or 1.0
    for k, (s, m) in enumerate(zip(secs, rows)):
        ext = s.extent()
        im0 = axes[0][k].imshow(np.where(s.open_frac > 0, s.fill, np.nan), origin="lower", extent=ext, cmap="copper",
                                vmin=0, vmax=1)
        sp = np.hypot(*s.velocity())
        im1 = axes[1][k].imshow(np.where(s.fill > 0.05, sp, np.nan), origin="lower", extent=ext, cmap="viridis",
                                vmin=0, vmax=vmax)
        axes[0][k].set_title(f"{m['label']}\nfill, t = {s.time:.2f} s", fontsize=7)
        axes[1][k].set_title("|u| (m/s)", fontsize=7)
        for ax in (axes[0][k], axes[1][k]):
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
    fig.colorbar(im0, ax=axes[0].tolist(), shrink=0.8, label="fill")
    fig.colorbar(im1, ax=axes[1].tolist(), shrink=0.8, label="|u| (m/s)")
    fig.savefig(os.path.join(a.out, "fields.png"), dpi=100)
    plt.close(fig)

    report = {"runs": rows, "reference": ref["label"]}
    drum_metrics.write_json(os.path.join(a.out, "report.json"), report)
    md = [f"# {a.title or 'lbm_drum against finite-volume runs'}", "",
          "Measured by `postprocess/drum_metrics.py` (one implementation for all runs). Figures: mean over the last "
          "quarter revolution of outputs (range in brackets), at the run's latest time otherwise; differences "
          "from the first run.", "",
          "| run | t (s) | regime | " + " | ".join(h for _, h, _ in FIGS) + " |",
          "| --- | --- | --- | " + " | ".join("---" for _ in FIGS) + " |"]
    for m in rows:
        cells = []
        for key, _, f in FIGS:
            scale = 1e3 if key == "flowing_layer_m" else 1.0
            w = m["window"][key] if m["window"] else None
            if w:
                c = f"{fmt(w['mean'] * scale, f)} ({fmt(w['min'] * scale, f)}-{fmt(w['max'] * scale, f)})"
            else:
                c = fmt(None if m[key] is None else m[key] * scale, f)
            d = m["difference_from_first"][key]
            if m is not ref and d is not None:
                c += f", {'+' if d >= 0 else ''}{fmt(d * scale, f)}"
            cells.append(c)
        md.append(f"| {m['label']} | {m['time_s']:.2f} | {m['regime']} | " + " | ".join(cells) + " |")
    md += ["", "| run | cells | time steps | simulated (s) | wall (s) | threads | cell updates/s | wall s per simulated s |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for m in rows:
        c = m["cost"]
        per = c["wall_s"] / c["simulated_s"] if c["wall_s"] and c["simulated_s"] else None
        md.append(f"| {m['label']} | {c['cells']} | {c['steps']} | {fmt(c['simulated_s'], '{:.2f}')} | "
                  f"{fmt(c['wall_s'], '{:.1f}')} | {c['threads']} | {fmt(c['active_cell_updates_per_s'], '{:.3g}')} | "
                  f"{fmt(per, '{:.3g}')} |")
    md += ["", "lbm_drum's cells: the whole lattice box; its cell updates per second count the updated (liquid) "
           "cells (MFLUPS). interFoam's: the mesh's cells times the time steps over interFoam's wall time.", "",
           "![surfaces](surfaces.png)", "![profiles](profiles.png)", "![fields](fields.png)", ""]
    with open(os.path.join(a.out, "report.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md[4:4 + 2 + len(rows)]))
    print(f"-> {a.out}/report.md")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Fill and speed of drum runs from their VTK output, one row per run:
plot_drum_fields.py OUTDIR [OUTDIR ...] --png FILE [--time T]

Each OUTDIR is an lbm_drum output directory. The snapshot is the one of the .pvd series nearest
to T (the last one by default), read with VTK's own reader (drumpost/lbm_output.py); the fields
are averaged along the drum axis (z) over the cells between the end walls. The speed is drawn
where the fill exceeds 0.05, with the velocity as arrows."""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from drumpost import lbm_output  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+")
    p.add_argument("--png", required=True)
    p.add_argument("--time", type=float, default=None, help="simulated time of the snapshot, s (default: last)")
    p.add_argument("--labels", nargs="*", default=None, help="one label per OUTDIR")
    a = p.parse_args()
    fig, axes = plt.subplots(len(a.dirs), 2, figsize=(9.5, 4.1 * len(a.dirs)), squeeze=False)
    for k, d in enumerate(a.dirs):
        if not lbm_output.is_output_dir(d):
            raise SystemExit(f"{d}: not an lbm_drum output directory (case.resolved.toml and a .pvd series)")
        sec = lbm_output.read(d, a.time)
        t, fill, ext, R = sec.time, sec.fill, sec.extent(), sec.radius
        u = np.stack(sec.velocity(), axis=-1)
        speed = np.hypot(u[..., 0], u[..., 1])
        label = a.labels[k] if a.labels and k < len(a.labels) else os.path.basename(os.path.normpath(d))
        im0 = axes[k][0].imshow(fill, origin="lower", extent=ext, cmap="copper", vmin=0, vmax=1)
        fig.colorbar(im0, ax=axes[k][0], label="fill")
        im1 = axes[k][1].imshow(np.where(fill > 0.05, speed, np.nan), origin="lower", extent=ext, cmap="viridis")
        fig.colorbar(im1, ax=axes[k][1], label="|u| (m/s)")
        ny, nx = fill.shape
        step = max(1, nx // 24)
        xs = np.linspace(ext[0], ext[1], nx, endpoint=False) + 0.5 * (ext[1] - ext[0]) / nx
        ys = np.linspace(ext[2], ext[3], ny, endpoint=False) + 0.5 * (ext[3] - ext[2]) / ny
        X, Y = np.meshgrid(xs[::step], ys[::step])
        mask = fill[::step, ::step] > 0.5
        axes[k][1].quiver(X[mask], Y[mask], u[::step, ::step, 0][mask], u[::step, ::step, 1][mask], color="w",
                          width=0.003)
        for ax, what in zip(axes[k], ("fill", "speed")):
            ax.set_aspect("equal")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
            ax.add_patch(plt.Circle(sec.centre, R, fill=False, color="k", lw=0.8))
            ax.set_title(f"{label}: {what} at t = {t:.2f} s", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.png, dpi=90)


if __name__ == "__main__":
    main()

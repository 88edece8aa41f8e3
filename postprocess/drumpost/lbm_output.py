"""An lbm_drum output directory -> Section: the snapshot of the .pvd series nearest to a time (the
last by default), read with VTK's own reader, averaged along the drum axis over the cells between
the end walls (or one plane: the mid-plane for plane="mid")."""
import glob
import os
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

from .section import Section

FLUID, WALL, INTERFACE = 1, 2, 4  # lbm/field/flag_field.hpp


def is_output_dir(path):
    return os.path.isfile(os.path.join(path, "case.resolved.toml")) and bool(glob.glob(os.path.join(path, "*.pvd")))


def case(outdir):
    with open(os.path.join(outdir, "case.resolved.toml"), "rb") as f:
        return tomllib.load(f)


def snapshots(outdir):
    """[(time_s, path)] of the .pvd series, in time order."""
    pvd = glob.glob(os.path.join(outdir, "*.pvd"))
    if not pvd:
        raise SystemExit(f"{outdir}: no .pvd series (is it an lbm_drum output directory with output.vtk = true?)")
    entries = [(float(e.get("timestep")), os.path.join(outdir, e.get("file")))
               for e in ET.parse(pvd[0]).getroot().iter("DataSet")]
    if not entries:
        raise SystemExit(f"{pvd[0]}: no snapshots")
    return sorted(entries)


def pick(entries, time):
    return entries[-1] if time is None else min(entries, key=lambda e: abs(e[0] - time))


def read_image(path):
    """The cell arrays of a snapshot: a .vti, or the .pvti of a run on MPI ranks (its pieces)."""
    r = vtk.vtkXMLPImageDataReader() if path.endswith(".pvti") else vtk.vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    im = r.GetOutput()
    if im is None or im.GetNumberOfCells() == 0:
        raise SystemExit(f"{path}: not a readable VTK image")
    nx, ny, nz = [max(1, d - 1) for d in im.GetDimensions()]
    cd = im.GetCellData()
    arrays = {}
    for k in range(cd.GetNumberOfArrays()):
        name = cd.GetArrayName(k)
        a = vtk_to_numpy(cd.GetArray(k)).astype(np.float64)
        arrays[name] = a.reshape((nz, ny, nx) + ((a.shape[1],) if a.ndim == 2 else ()))
    return arrays, im.GetOrigin(), im.GetSpacing()


def read(outdir, time=None, plane="average"):
    """Section of the snapshot nearest to `time` (None: the last one)."""
    c = case(outdir)
    t, path = pick(snapshots(outdir), time)
    a, origin, spacing = read_image(path)
    flags = a["flags"].astype(np.int64)
    nz = flags.shape[0]
    if plane == "mid":
        sl = slice(nz // 2, nz // 2 + 1)
        flags = flags[sl]
        a = {k: v[sl] for k, v in a.items()}
    opened = (flags & WALL) == 0
    liquid = (flags & (FLUID | INTERFACE)) != 0
    n_open = opened.sum(0)
    denom = np.maximum(n_open, 1)
    fill = np.where(opened, a["fill"], 0.0)
    u = np.where(liquid[..., None], a["velocity"], 0.0)
    sec = Section(
        fill=fill.sum(0) / denom,
        flux_x=(fill * u[..., 0]).sum(0) / denom,
        flux_y=(fill * u[..., 1]).sum(0) / denom,
        open_frac=n_open / nz,
        h=spacing[0], x0=origin[0] + 0.5 * spacing[0], y0=origin[1] + 0.5 * spacing[1],
        centre=(0.0, 0.0), radius=float(c["drum"]["radius"]), omega=float(c["drum"]["omega"]),
        time=t, source=path, kind="lbm")
    # Further fields for pictures: averaged over the grains (fill-weighted) where there are any.
    wsum = np.maximum(fill.sum(0), 1e-12)
    for name in ("pressure", "inertial_number", "viscosity", "shear_rate"):
        if name in a:
            sec.extra[name] = np.where(fill.sum(0) > 1e-9, (fill * np.where(liquid, a[name], 0.0)).sum(0) / wsum,
                                       np.nan)
    return sec

"""Synthetic drum fields with a known answer, written as an lbm_drum output directory and as an
OpenFOAM case: a flat bed surface at a given angle, at a given distance below the axis, and a
velocity along the surface that changes sign at a given depth (the flowing layer)."""
import json
import math
import os
import subprocess

import numpy as np
import vtk
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


class Flat:
    """Surface line through the point at `depth_axis` below the axis along the downward normal, at
    `angle_deg` (rising to +x); u_parallel = u0 (layer - depth) / layer along the surface."""

    def __init__(self, R=0.1, angle_deg=25.0, depth_axis=0.04, layer=0.012, u0=0.1, omega=0.3):
        self.R, self.angle, self.depth_axis, self.layer, self.u0, self.omega = R, angle_deg, depth_axis, layer, u0, omega
        a = math.radians(angle_deg)
        self.t = np.array([math.cos(a), math.sin(a)])     # along the surface (towards +x)
        self.n = np.array([math.sin(a), -math.cos(a)])    # normal, down into the bed

    def depth(self, x, y):
        """Depth below the surface (negative above it)."""
        return x * self.n[0] + y * self.n[1] - self.depth_axis

    def velocity(self, x, y):
        up = self.u0 * (self.layer - self.depth(x, y)) / self.layer
        return up * self.t[0], up * self.t[1]

    def fill_cell(self, xc, yc, h, sub=8):
        """Fraction of the square cell of centre (xc, yc) and side h below the surface and inside R."""
        o = (np.arange(sub) + 0.5) / sub - 0.5
        X = xc[..., None, None] + h * o[None, None, :, None] * np.ones((1, 1, 1, sub))
        Y = yc[..., None, None] + h * o[None, None, None, :] * np.ones((1, 1, sub, 1))
        below = (self.depth(X, Y) > 0) & (np.hypot(X, Y) < self.R)
        return below.mean(axis=(-1, -2))


def write_lbm(flat, outdir, cells_across=64, nz=1):
    """An lbm_drum-like output directory: case.resolved.toml, drum.pvd, vtk/drum_000000.vti."""
    os.makedirs(os.path.join(outdir, "vtk"), exist_ok=True)
    h = 2 * flat.R / cells_across
    n = cells_across // 2 + 2
    nx = ny = 2 * n
    xc = (-n + 0.5 + np.arange(nx)) * h
    X, Y = np.meshgrid(xc, xc)
    fill = flat.fill_cell(X, Y, h)
    r = np.hypot(X, Y)
    flags = np.where(r > flat.R, 2, np.where(fill >= 1, 1, np.where(fill > 0, 4, 8)))
    ux, uy = flat.velocity(X, Y)
    liquid = (flags & 5) != 0
    vel = np.zeros((ny, nx, 3))
    vel[..., 0], vel[..., 1] = np.where(liquid, ux, 0), np.where(liquid, uy, 0)
    im = vtk.vtkImageData()
    im.SetDimensions(nx + 1, ny + 1, nz + 1)
    im.SetOrigin(-n * h, -n * h, -0.5 * nz * h)
    im.SetSpacing(h, h, h)

    def add(name, a, comps=1):
        a = np.repeat(a[None], nz, axis=0)
        v = numpy_to_vtk(a.reshape(-1, comps) if comps > 1 else a.ravel(), deep=True)
        v.SetName(name)
        im.GetCellData().AddArray(v)
    add("fill", fill.astype(np.float32))
    add("velocity", vel.astype(np.float32), 3)
    add("flags", flags.astype(np.uint8))
    # Fields the pictures draw: a hydrostatic pressure, a viscosity capped in the bed, I from the shear.
    depth = np.maximum(flat.depth(X, Y), 0)
    gd = np.where(depth < flat.layer, flat.u0 / flat.layer, 1e-4)
    add("pressure", (1476 * 9.81 * depth).astype(np.float32))
    add("shear_rate", gd.astype(np.float32))
    add("inertial_number", (1.09e-3 * gd / np.sqrt(np.maximum(9.81 * depth, 1e-3))).astype(np.float32))
    add("viscosity", np.minimum(0.4 * 9.81 * depth / gd, 16.0).astype(np.float32))
    w = vtk.vtkXMLImageDataWriter()
    w.SetFileName(os.path.join(outdir, "vtk", "drum_000000.vti"))
    w.SetInputData(im)
    w.Write()
    with open(os.path.join(outdir, "drum.pvd"), "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                '    <DataSet timestep="1" part="0" file="vtk/drum_000000.vti"/>\n  </Collection>\n</VTKFile>\n')
    with open(os.path.join(outdir, "case.resolved.toml"), "w") as f:
        f.write(f'[scene]\nkind = "drum"\n\n[drum]\nradius = {flat.R}\nomega = {flat.omega}\naxial = "periodic"\n'
                f'\n[numerics]\ncells_across = {cells_across}\nprecision = "double"\n')
    with open(os.path.join(outdir, "summary.json"), "w") as f:
        json.dump({"status": "ok", "steps": 1000, "time_s": 1.0, "wall_s": 2.0, "cells": nx * ny * nz,
                   "mlups": nx * ny * nz * 1000 / 2.0 / 1e6, "mflups": 0.3 * nx * ny * nz * 1000 / 2.0 / 1e6}, f)
    return h


def foam_env():
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    return env


def make_mesh(case_dir, mesh, cells_across, case_file="cases/reference/fill30_omega0.3.toml"):
    """An interFoam drum case from make_case.py, meshed (blockMesh, and topoSet + subsetMesh for the
    staircase mesh), with nothing run."""
    subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "postprocess", "fv", "make_case.py"),
                    os.path.join(ROOT, case_file), case_dir, "--variant", "newtonian", "--mesh", mesh,
                    "--cells-across", str(cells_across), "--overwrite"], check=True, capture_output=True)
    steps = [["blockMesh"]]
    if mesh == "staircase":
        steps += [["topoSet"], ["subsetMesh", "drum", "-patch", "walls", "-overwrite"]]
    for s in steps:
        subprocess.run(s, cwd=case_dir, check=True, capture_output=True, env=foam_env())


def cell_centres(case_dir):
    r = vtk.vtkOpenFOAMReader()
    r.SetFileName(os.path.join(case_dir, "system", "controlDict"))
    r.CreateCellToPointOff()
    r.UpdateInformation()
    for k in range(r.GetNumberOfPatchArrays()):
        r.SetPatchArrayStatus(r.GetPatchArrayName(k), 1 if r.GetPatchArrayName(k) == "internalMesh" else 0)
    r.Update()
    it = r.GetOutput().NewIterator()
    it.InitTraversal()
    mesh = it.GetCurrentDataObject()
    cc = vtk.vtkCellCenters()
    cc.SetInputData(mesh)
    cc.Update()
    return vtk_to_numpy(cc.GetOutput().GetPoints().GetData()).astype(np.float64)


def _foam_field(path, cls, obj, dims, values, boundary):
    n = len(values)
    if cls == "volScalarField":
        body = "\n".join(f"{v:.10g}" for v in values)
    else:
        body = "\n".join(f"({v[0]:.10g} {v[1]:.10g} {v[2]:.10g})" for v in values)
    typ = "scalar" if cls == "volScalarField" else "vector"
    with open(path, "w") as f:
        f.write(f"FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {cls};\n    object {obj};\n}}\n"
                f"dimensions {dims};\ninternalField nonuniform List<{typ}> {n}\n(\n{body}\n);\n"
                f"boundaryField\n{{\n{boundary}\n}}\n")


def write_foam_time(flat, case_dir, cells_across, time_name="1"):
    """A time folder of synthetic alpha.grains and U on the case's mesh: alpha is the fraction of
    each cell below the surface, estimated from the signed distance of its centre over its size."""
    c = cell_centres(case_dir)
    d = flat.depth(c[:, 0], c[:, 1])
    h = 2 * flat.R / cells_across
    alpha = np.clip(0.5 + d / h, 0, 1)
    ux, uy = flat.velocity(c[:, 0], c[:, 1])
    U = np.stack([ux, uy, np.zeros_like(ux)], axis=1)
    os.makedirs(os.path.join(case_dir, time_name), exist_ok=True)
    bs = "    walls { type zeroGradient; }\n    frontAndBack { type empty; }"
    bu = "    walls { type fixedValue; value uniform (0 0 0); }\n    frontAndBack { type empty; }"
    _foam_field(os.path.join(case_dir, time_name, "alpha.grains"), "volScalarField", "alpha.grains",
                "[0 0 0 0 0 0 0]", alpha, bs)
    _foam_field(os.path.join(case_dir, time_name, "U"), "volVectorField", "U", "[0 1 -1 0 0 0 0]", U, bu)

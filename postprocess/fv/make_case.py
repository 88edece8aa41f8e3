#!/usr/bin/python3
"""Write an OpenFOAM (interFoam, v1912 dictionaries) case of the same rotating drum as an lbm_drum
case file: make_case.py CASE.toml OUTDIR --variant V [--mesh ogrid|staircase] [--set key=value]...

The drum, fill, omega, spin-up and material come from CASE.toml over lbm_drum's default case
(cases/default.toml, drumpost/case.py); --set overrides a key as in lbm_drum. The phases are `grains` (bulk density
phi rho_p) and `air`; gravity is -y; the wall turns with rotatingWallVelocity (omega ramped over
drum.spin_up); the bed at rest is set by setFields (a flat bed holding the fill fraction).

Meshes (cells of 2 R / numerics.cells_across):
  ogrid      a blockMesh O-grid of the cylinder: a central square and four blocks out to the arc
             (for users' own OpenFOAM builds; Debian's v1912 interFoam diverges on it here, see
             docs/fv-comparison.md)
  staircase  a Cartesian box cut to the cylinder: blockMesh, topoSet cylinderToCell, subsetMesh;
             one wall patch (runs with Debian's v1912)
2D (one cell, `empty` front and back) for drum.axial = "periodic", 3D with turning end walls
otherwise.

Variants of the grain viscosity (P0: the reference pressure, stated in drum.json and the case):
  mu_i_const_p     nu = min(mu(I) P0 / (phi rho_p gammadot), nu_max) with I = d gammadot / sqrt(P0 / rho_p):
                   the constant-pressure mu(I) of earlier studies, tabulated for strainRateFunction
  newtonian        nu = material.nu (or --nu)
  herschel_bulkley tau0 = mu_s P0 / (phi rho_p), k = (mu_m - mu_s) P0 d / (I0 phi rho_p sqrt(P0 / rho_p)),
                   n = 1 (mu(I) at P0 linearised at small I), nu0 = nu_max
  mu_i             the pressure-dependent mu(I) of the reference paper, for a compiled viscosity
                   library (not part of Debian's OpenFOAM): writes `libs (LIB)` in controlDict and
                   the model's coefficients in the keys of OpenFOAM-muI (libviscositymuI, model
                   muI; --mu-i-model, --mu-i-lib rename them; docs/fv-comparison.md)
P0 defaults to the bed's mean hydrostatic pressure at rest, phi rho_p g H / 2 with H the bed's
depth at the drum's lowest point (--p0 overrides).

Also written: drum.json (the drum's geometry, omega, the variant's parameters, for drum_metrics.py
and compare.py) and Allrun (what fv/run.sh runs)."""
import argparse
import json
import math
import os
import shutil
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from drumpost import case as drum_case  # noqa: E402

VARIANTS = ("mu_i_const_p", "newtonian", "herschel_bulkley", "mu_i")
AIR_NU, AIR_RHO = 1.48e-5, 1.2

HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
  Written by lbm_drum's postprocess/fv/make_case.py for OpenFOAM v1912 (interFoam)
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{loc}";
    object      {obj};
}}
"""


def fail(msg):
    print(f"make_case.py: {msg}", file=sys.stderr)
    sys.exit(2)


def bed_height(R, fill):
    """y of a flat bed (drum axis at 0) whose circular segment holds `fill` of the cross-section."""
    lo, hi = -R, R
    for _ in range(200):
        y = 0.5 * (lo + hi)
        th = 2 * math.acos(max(-1.0, min(1.0, -y / R)))  # central angle of the segment below y
        area = 0.5 * R * R * (th - math.sin(th))
        lo, hi = (y, hi) if area < fill * math.pi * R * R else (lo, y)
    return 0.5 * (lo + hi)


def mu_i_nu(gd, m, P0, nu_max):
    rho_b = m["phi"] * m["rho_p"]
    I = m["d"] * gd / math.sqrt(P0 / m["rho_p"])
    mu = m["mu_s"] + (m["mu_m"] - m["mu_s"]) / (1 + m["I0"] / I)
    return min(mu * P0 / (rho_b * gd), nu_max)


def write(path, cls, loc, obj, body):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(HEADER.format(cls=cls, loc=loc, obj=obj))
        f.write(body)
        f.write("\n// ************************************************************************* //\n")


def ogrid(R, h, periodic, L, nz):
    """blockMeshDict of an O-grid: a central square of half-side s = 0.55 R / sqrt(2) rotated by 45
    degrees (corners on the diagonals at 0.55 R), four blocks out to the arc."""
    n_sq = max(4, round(0.55 * math.sqrt(2) * R / h))  # cells along a side of the square
    n_r = max(3, round(0.45 * R / h))                   # cells from the square to the wall
    c, e = 0.55 * R / math.sqrt(2), R / math.sqrt(2)
    z0, z1 = -L / 2, L / 2
    pts = []
    for z in (z0, z1):
        pts += [(-c, -c, z), (c, -c, z), (c, c, z), (-c, c, z), (-e, -e, z), (e, -e, z), (e, e, z), (-e, e, z)]
    v = "\n".join(f"    ({x:.10g} {y:.10g} {z:.10g})  // {k}" for k, (x, y, z) in enumerate(pts))
    def blk(a, b, c_, d, nx, ny):
        return f"    hex ({a} {b} {c_} {d} {a + 8} {b + 8} {c_ + 8} {d + 8}) ({nx} {ny} {nz}) simpleGrading (1 1 1)"
    blocks = "\n".join([
        blk(0, 1, 2, 3, n_sq, n_sq),            # centre
        blk(4, 5, 1, 0, n_sq, n_r),             # bottom: outer edge 4-5 to inner 0-1
        blk(1, 5, 6, 2, n_r, n_sq),             # right
        blk(3, 2, 6, 7, n_sq, n_r),             # top
        blk(4, 0, 3, 7, n_r, n_sq)])            # left
    arcs = []
    for z, off in ((z0, 0), (z1, 8)):
        arcs += [f"    arc {4 + off} {5 + off} (0 {-R:.10g} {z:.10g})", f"    arc {5 + off} {6 + off} ({R:.10g} 0 {z:.10g})",
                 f"    arc {6 + off} {7 + off} (0 {R:.10g} {z:.10g})", f"    arc {7 + off} {4 + off} ({-R:.10g} 0 {z:.10g})"]
    side = "    (4 5 13 12)\n    (5 6 14 13)\n    (6 7 15 14)\n    (7 4 12 15)"
    faces0 = "    (0 3 2 1)\n    (4 0 1 5)\n    (1 2 6 5)\n    (3 7 6 2)\n    (4 7 3 0)"
    faces1 = "    (8 9 10 11)\n    (12 13 9 8)\n    (9 13 14 10)\n    (11 10 14 15)\n    (12 8 11 15)"
    ends = "frontAndBack\n    {\n        type %s;\n        faces\n        (\n%s\n%s\n        );\n    }" % (
        "empty" if periodic else "wall", faces0, faces1)
    body = f"""
convertToMeters 1;

vertices
(
{v}
);

blocks
(
{blocks}
);

edges
(
{chr(10).join(arcs)}
);

boundary
(
    walls
    {{
        type wall;
        faces
        (
{side}
        );
    }}
    {ends}
);
"""
    cells = (n_sq * n_sq + 4 * n_sq * n_r) * nz
    return body, cells


def box(R, h, periodic, L, nz):
    """blockMeshDict of the box [-R - h, R + h]^2 (cells of h) that topoSet/subsetMesh cut to the cylinder."""
    n = 2 * math.ceil(R / h) + 2
    a = n * h / 2
    z0, z1 = -L / 2, L / 2
    body = f"""
convertToMeters 1;

vertices
(
    ({-a:.10g} {-a:.10g} {z0:.10g}) ({a:.10g} {-a:.10g} {z0:.10g}) ({a:.10g} {a:.10g} {z0:.10g}) ({-a:.10g} {a:.10g} {z0:.10g})
    ({-a:.10g} {-a:.10g} {z1:.10g}) ({a:.10g} {-a:.10g} {z1:.10g}) ({a:.10g} {a:.10g} {z1:.10g}) ({-a:.10g} {a:.10g} {z1:.10g})
);

blocks
(
    hex (0 1 2 3 4 5 6 7) ({n} {n} {nz}) simpleGrading (1 1 1)
);

edges ();

boundary
(
    walls
    {{
        type wall;
        faces ((0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2));
    }}
    frontAndBack
    {{
        type {"empty" if periodic else "wall"};
        faces ((0 3 2 1) (4 5 6 7));
    }}
);
"""
    return body, n * n * nz


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case")
    p.add_argument("outdir")
    p.add_argument("--variant", required=True, choices=VARIANTS)
    p.add_argument("--mesh", default="staircase", choices=("ogrid", "staircase"))
    p.add_argument("--set", action="append", default=[], metavar="section.key=value")
    p.add_argument("--cells-across", type=int, default=None, help="default: numerics.cells_across of the case")
    p.add_argument("--p0", type=float, default=None, help="reference pressure P0, Pa (default: phi rho_p g H / 2)")
    p.add_argument("--nu", type=float, default=None, help="newtonian: kinematic viscosity, m2/s (default: material.nu)")
    p.add_argument("--nu-max", type=float, default=None, help="viscosity cap, m2/s (default: material.nu_max)")
    p.add_argument("--end-time", type=float, default=None, help="s (default: run.end_time)")
    p.add_argument("--write-interval", type=float, default=None, help="s (default: run.output_interval)")
    p.add_argument("--max-dt", type=float, default=1e-4, help="largest time step, s (the paper's 1e-4)")
    p.add_argument("--max-co", type=float, default=0.5, help="largest Courant number")
    p.add_argument("--mu-i-model", default="muI", help="mu_i: the transportModel name of the library")
    p.add_argument("--mu-i-lib", default="libviscositymuI.so", help="mu_i: the library to load")
    p.add_argument("--ranks", type=int, default=2, help="MPI ranks of system/decomposeParDict (fv/run.sh --np)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing OUTDIR")
    a = p.parse_args()

    try:
        case = drum_case.load(a.case, a.set)
    except drum_case.CaseError as e:
        fail(str(e))
    if case["scene"]["kind"] != "drum":
        fail(f"{a.case}: scene.kind = {case['scene']['kind']!r}: only the drum has an FV counterpart")
    d, m = case["drum"], case["material"]
    R, omega, fill, spin = float(d["radius"]), float(d["omega"]), float(d["fill"]), float(d["spin_up"])
    periodic = d["axial"] == "periodic"
    N = a.cells_across or int(case["numerics"]["cells_across"])
    h = 2 * R / N
    g = float(case["scene"]["gravity"])
    if not (0 < fill < 1):
        fail(f"drum.fill = {fill}: the FV case needs a free surface, 0 < fill < 1")
    if os.path.exists(a.outdir) and os.listdir(a.outdir) and not a.overwrite:
        fail(f"{a.outdir} exists and is not empty (use --overwrite to replace it)")
    if a.overwrite and os.path.isdir(a.outdir):
        shutil.rmtree(a.outdir)
    L = float(d["length"]) if not periodic else h
    nz = 1 if periodic else max(2, round(float(d["length"]) / h))
    rho_b = float(m["phi"]) * float(m["rho_p"])
    yb = bed_height(R, fill)
    P0 = a.p0 if a.p0 is not None else rho_b * g * (yb + R) / 2
    nu_max = a.nu_max if a.nu_max is not None else float(m["nu_max"])
    end_time = a.end_time if a.end_time is not None else float(case["run"]["end_time"])
    wint = a.write_interval if a.write_interval is not None else float(case["run"]["output_interval"])
    o = a.outdir

    # ---- viscosity of the grains
    info = {"variant": a.variant, "P0_Pa": P0, "nu_max_m2_s": nu_max, "rho_grains_kg_m3": rho_b}
    libs = ""
    if a.variant == "mu_i_const_p":
        if m["model"] != "mu_i":
            fail(f"--variant mu_i_const_p needs material.model = \"mu_i\" (the case has {m['model']!r})")
        # Table nu(gammadot) on a log grid from where nu reaches nu_max to far above any shear rate;
        # strainRateFunction interpolates linearly and clamps outside (nu_max below, the last value above).
        mp = {k: float(m[k]) for k in ("d", "rho_p", "phi", "mu_s", "mu_m", "I0")}
        lo = 1e-8
        while mu_i_nu(lo, mp, P0, nu_max) >= nu_max and lo < 1e6:
            lo *= 1.05
        lo /= 1.05
        pts = [(0.0, nu_max)]
        x = lo
        while x < 1e4:
            pts.append((x, mu_i_nu(x, mp, P0, nu_max)))
            x *= 1.08
        table = "\n".join(f"            ({x:.8g} {v:.8g})" for x, v in pts)
        grains = f"""    transportModel  strainRateFunction;
    strainRateFunctionCoeffs
    {{
        // nu(gammadot) = min(mu(I) P0 / (phi rho_p gammadot), nu_max), I = d gammadot / sqrt(P0 / rho_p)
        // P0 = {P0:.6g} Pa, mu_s = {mp['mu_s']}, mu_m = {mp['mu_m']}, I0 = {mp['I0']}, d = {mp['d']} m,
        // rho_p = {mp['rho_p']} kg/m3, phi = {mp['phi']}, nu_max = {nu_max:.6g} m2/s
        function table
        (
{table}
        );
    }}"""
        info["table_points"] = len(pts)
        info["gammadot_at_nu_max_1_s"] = lo
    elif a.variant == "newtonian":
        nu = a.nu if a.nu is not None else float(m["nu"])
        grains = f"    transportModel  Newtonian;\n    nu              {nu:.8g};"
        info["nu_m2_s"] = nu
    elif a.variant == "herschel_bulkley":
        tau0 = float(m["mu_s"]) * P0 / rho_b
        k = (float(m["mu_m"]) - float(m["mu_s"])) * P0 * float(m["d"]) / (
            float(m["I0"]) * rho_b * math.sqrt(P0 / float(m["rho_p"])))
        grains = f"""    transportModel  HerschelBulkley;
    HerschelBulkleyCoeffs
    {{
        // tau0 = mu_s P0 / (phi rho_p), k = (mu_m - mu_s) P0 d / (I0 phi rho_p sqrt(P0 / rho_p)), n = 1, P0 = {P0:.6g} Pa
        k               {k:.8g};
        n               1;
        tau0            {tau0:.8g};
        nu0             {nu_max:.8g};
    }}"""
        info.update({"tau0_m2_s2": tau0, "k_m2_s": k, "n": 1})
    else:  # mu_i: a compiled library's model
        # Keys of the OpenFOAM-muI library (github.com/alexjarosch/OpenFOAM-muI, libviscositymuI, model
        # muI): nu = max(min(mu(I) peff / (2 rhog ||D||), nuMax), nuMin), I = 2 dg ||D|| / sqrt(peff / rhog),
        # peff = max(p - rhoAir g.h, pMin). Its one density rhog is set to the bulk density phi rho_p
        # (the stress scale of nu, as in the paper) and dg to d / sqrt(phi), so that its I equals
        # lbm_drum's d gammadot / sqrt(P / rho_p).
        phi = float(m["phi"])
        libs = f'libs ("{a.mu_i_lib}");\n'
        grains = f"""    transportModel  {a.mu_i_model};
    {a.mu_i_model}Coeffs
    {{
        // The pressure-dependent mu(I) law of the reference paper (eq. 5-6), for a compiled library:
        // nu = min(mu(I) p / (phi rho_p gammadot), nuMax), mu(I) = mus + (mud - mus) / (1 + I0 / I),
        // I = d gammadot / sqrt(p / rho_p). rhog = phi rho_p, dg = d / sqrt(phi) (see make_case.py).
        mus             {float(m['mu_s']):.8g};
        mud             {float(m['mu_m']):.8g};
        I0              {float(m['I0']):.8g};
        dg              {float(m['d']) / math.sqrt(phi):.8g};
        rhog            {rho_b:.8g};
        nuMax           {nu_max:.8g};
        nuMin           1e-05;
        pMin            1.0;
        rmHydAirP       true;
        rhoAir          {AIR_RHO};
        alphaSmall      0.01;
    }}"""
        info.update({"library": a.mu_i_lib, "model": a.mu_i_model, "rhog_kg_m3": rho_b,
                     "dg_m": float(m["d"]) / math.sqrt(phi)})

    write(f"{o}/constant/transportProperties", "dictionary", "constant", "transportProperties", f"""
phases (grains air);

grains
{{
{grains}
    rho             {rho_b:.8g};
}}

air
{{
    transportModel  Newtonian;
    nu              {AIR_NU};
    rho             {AIR_RHO};
}}

sigma           0;
""")
    write(f"{o}/constant/g", "uniformDimensionedVectorField", "constant", "g",
          f"\ndimensions      [0 1 -2 0 0 0 0];\nvalue           (0 {-g:.8g} 0);\n")
    write(f"{o}/constant/turbulenceProperties", "dictionary", "constant", "turbulenceProperties",
          "\nsimulationType  laminar;\n")

    # ---- mesh
    if a.mesh == "ogrid":
        bm, cells = ogrid(R, h, periodic, L, nz)
    else:
        bm, cells = box(R, h, periodic, L, nz)
        write(f"{o}/system/topoSetDict", "dictionary", "system", "topoSetDict", f"""
actions
(
    {{
        name    drum;
        type    cellSet;
        action  new;
        source  cylinderToCell;
        sourceInfo
        {{
            p1      (0 0 {-L:.10g});
            p2      (0 0 {L:.10g});
            radius  {R:.10g};
        }}
    }}
);
""")
        cells = None  # known after subsetMesh (fv/run.sh records it)
    write(f"{o}/system/blockMeshDict", "dictionary", "system", "blockMeshDict", bm)

    # ---- fields
    if spin > 0:
        om = f"table ((0 0) ({spin:.8g} {omega:.8g}) (1e30 {omega:.8g}))"
    else:
        om = f"constant {omega:.8g}"
    wallU = f"""    {{
        type            rotatingWallVelocity;
        origin          (0 0 0);
        axis            (0 0 1);
        omega           {om};
        value           uniform (0 0 0);
    }}"""
    ends_u = "    frontAndBack\n    {\n        type empty;\n    }" if periodic else "    frontAndBack\n" + wallU
    ends_s = "    frontAndBack\n    {\n        type empty;\n    }" if periodic else \
        "    frontAndBack\n    {\n        type zeroGradient;\n    }"
    ends_p = "    frontAndBack\n    {\n        type empty;\n    }" if periodic else \
        "    frontAndBack\n    {\n        type fixedFluxPressure;\n        value uniform 0;\n    }"
    write(f"{o}/0/U", "volVectorField", "0", "U", f"""
dimensions      [0 1 -1 0 0 0 0];
internalField   uniform (0 0 0);
boundaryField
{{
    walls
{wallU}
{ends_u}
}}
""")
    write(f"{o}/0/alpha.grains.orig", "volScalarField", "0", "alpha.grains", f"""
dimensions      [0 0 0 0 0 0 0];
internalField   uniform 0;
boundaryField
{{
    walls
    {{
        type zeroGradient;
    }}
{ends_s}
}}
""")
    write(f"{o}/0/p_rgh", "volScalarField", "0", "p_rgh", f"""
dimensions      [1 -1 -2 0 0 0 0];
internalField   uniform 0;
boundaryField
{{
    walls
    {{
        type fixedFluxPressure;
        value uniform 0;
    }}
{ends_p}
}}
""")
    write(f"{o}/system/setFieldsDict", "dictionary", "system", "setFieldsDict", f"""
defaultFieldValues
(
    volScalarFieldValue alpha.grains 0
);

regions
(
    boxToCell
    {{
        box (-1e3 -1e3 -1e3) (1e3 {yb:.10g} 1e3);  // the flat bed at rest holding fill {fill}
        fieldValues
        (
            volScalarFieldValue alpha.grains 1
        );
    }}
);
""")

    # ---- control, schemes, solution
    write(f"{o}/system/controlDict", "dictionary", "system", "controlDict", f"""
{libs}application     interFoam;
startFrom       latestTime;
startTime       0;
stopAt          endTime;
endTime         {end_time:.8g};
deltaT          {min(a.max_dt, 1e-5):.8g};
writeControl    adjustableRunTime;
writeInterval   {wint:.8g};
purgeWrite      0;
writeFormat     ascii;
writePrecision  8;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable yes;
adjustTimeStep  yes;
maxCo           {a.max_co};
maxAlphaCo      {a.max_co};
maxDeltaT       {a.max_dt:.8g};
""")
    write(f"{o}/system/fvSchemes", "dictionary", "system", "fvSchemes", """
ddtSchemes
{
    default         Euler;
}
gradSchemes
{
    default         Gauss linear;
}
divSchemes
{
    div(rhoPhi,U)   Gauss linearUpwind grad(U);
    div(phi,alpha)  Gauss vanLeer;
    div(phirb,alpha) Gauss linear;
    div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes
{
    default         Gauss linear corrected;
}
interpolationSchemes
{
    default         linear;
}
snGradSchemes
{
    default         corrected;
}
""")
    write(f"{o}/system/fvSolution", "dictionary", "system", "fvSolution", f"""
solvers
{{
    "alpha.grains.*"
    {{
        nAlphaCorr      2;
        nAlphaSubCycles 1;
        cAlpha          1;
        MULESCorr       yes;
        nLimiterIter    3;
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-8;
        relTol          0;
    }}
    "pcorr.*"
    {{
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-5;
        relTol          0;
    }}
    p_rgh
    {{
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-7;
        relTol          0.05;
    }}
    p_rghFinal
    {{
        $p_rgh;
        relTol          0;
    }}
    "(U|UFinal)"
    {{
        solver          PBiCGStab;
        preconditioner  DILU;
        tolerance       1e-8;
        relTol          0;
    }}
}}

PIMPLE
{{
    momentumPredictor yes;
    nOuterCorrectors 1;
    nCorrectors     3;
    nNonOrthogonalCorrectors {1 if a.mesh == "ogrid" else 0};
    pRefPoint       ({0.37 * h:.10g} {0.9 * R:.10g} {0.37 * L / nz:.10g});  // in the air, off any cell face
    pRefValue       0;
}}

relaxationFactors
{{
    equations
    {{
        ".*"        1;
    }}
}}
""")
    write(f"{o}/system/decomposeParDict", "dictionary", "system", "decomposeParDict", f"""
// fv/run.sh OUTDIR --np N sets numberOfSubdomains and n to N.
numberOfSubdomains {a.ranks};
method          simple;
simpleCoeffs
{{
    n               ({a.ranks} 1 1);
    delta           0.001;
}}
""")
    steps = ["blockMesh"]
    if a.mesh == "staircase":
        steps += ["topoSet", "subsetMesh drum -patch walls -overwrite"]
    steps += ["cp 0/alpha.grains.orig 0/alpha.grains", "setFields", "interFoam"]
    with open(f"{o}/Allrun", "w") as f:
        f.write("#!/bin/sh\n# What fv/run.sh runs, in order (with WM_PROJECT_DIR=/usr/share/openfoam).\ncd \"${0%/*}\" || exit 1\n")
        f.write("\n".join(steps) + "\n")
    os.chmod(f"{o}/Allrun", 0o755)
    meta = {
        "written_by": "postprocess/fv/make_case.py", "case_file": os.path.abspath(a.case), "sets": a.set,
        "radius_m": R, "centre_m": [0.0, 0.0], "omega_rad_s": omega, "spin_up_s": spin, "fill": fill,
        "axial": d["axial"], "length_m": float(d["length"]), "gravity_m_s2": g, "mesh": a.mesh,
        "cells_across": N, "h_m": h, "cells_axial": nz, "cells_expected": cells, "bed_height_m": yb,
        "end_time_s": end_time, "max_dt_s": a.max_dt, "max_co": a.max_co, "phase": "grains",
        "material": {k: m[k] for k in ("model", "d", "rho_p", "phi", "mu_s", "mu_m", "I0", "nu_max", "nu")},
    }
    meta.update(info)
    with open(f"{o}/drum.json", "w") as f:
        json.dump(meta, f, indent=1)
    print(f"{o}: interFoam case, variant {a.variant}, {a.mesh} mesh, {N} cells across (h = {h:.4g} m), "
          f"{'2D' if periodic else f'3D, {nz} cells between the end walls'}, P0 = {P0:.4g} Pa")


if __name__ == "__main__":
    main()

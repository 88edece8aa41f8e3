"""compare.py, speed_vs_error.py and figures.py on synthetic runs with known figures: the report's
differences, the Pareto interpolation, the exact Bagnold value, and every picture written."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "postprocess"))
import synthetic  # noqa: E402
import speed_vs_error  # noqa: E402

PP = os.path.join(ROOT, "postprocess")


class Reports(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="lbm_reports_")
        cls.lbm = os.path.join(cls.tmp, "lbm25")
        synthetic.write_lbm(synthetic.Flat(angle_deg=25.0), cls.lbm, 64)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_compare_report_holds_the_differences_and_the_costs(self):
        if shutil.which("blockMesh") is None:
            self.fail("OpenFOAM missing: Debian's openfoam package is needed (make test installs it)")
        fv = os.path.join(self.tmp, "fv28")
        synthetic.make_mesh(fv, "staircase", 64)
        synthetic.write_foam_time(synthetic.Flat(angle_deg=28.0, layer=0.015), fv, 64, time_name="1")
        with open(os.path.join(fv, "run_info.json"), "w") as f:
            json.dump({"cells": 3228, "time_steps": 10000, "end_time_s": 1.0, "wall_s": 100.0, "cpu_s": 98.0,
                       "cell_updates_per_s": 322800.0, "threads": 1}, f)
        out = os.path.join(self.tmp, "report")
        r = subprocess.run(["/usr/bin/python3", os.path.join(PP, "compare.py"), self.lbm, fv, "--out", out],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "report.json")) as f:
            rep = json.load(f)
        a, b = rep["runs"]
        self.assertAlmostEqual(b["difference_from_first"]["repose_angle_deg"], 3.0, delta=0.3)
        self.assertAlmostEqual(b["difference_from_first"]["flowing_layer_m"], 0.003, delta=0.0015)
        self.assertEqual(a["cost"]["solver"], "lbm_drum")
        self.assertEqual(b["cost"]["solver"], "interFoam")
        self.assertEqual(b["cost"]["cells"], 3228)
        with open(os.path.join(out, "report.md")) as f:
            md = f.read()
        self.assertIn("| interFoam newtonian (staircase, 64 across) |", md)
        self.assertIn("322800", md.replace("3.23e+05", "322800"))
        for png in ("surfaces.png", "profiles.png", "fields.png"):
            self.assertGreater(os.path.getsize(os.path.join(out, png)), 5000, png)
        bad = subprocess.run(["/usr/bin/python3", os.path.join(PP, "compare.py"), self.lbm,
                              os.path.join(self.tmp, "nothing"), "--out", out], capture_output=True, text=True)
        self.assertEqual(bad.returncode, 2)

    def test_pareto_interpolation_and_errors(self):
        pts = [{"time_s": t, "errors": {"angle": e}} for t, e in ((1.0, 1e-1), (10.0, 1e-2), (100.0, 1e-3), (50.0, 5e-2))]
        # on the front (1, 0.1), (10, 0.01), (100, 0.001): error 10^-1.5 at 10^0.5 s
        self.assertAlmostEqual(speed_vs_error.time_for(pts, "angle", 10 ** -1.5), 10 ** 0.5, places=9)
        self.assertEqual(speed_vs_error.time_for(pts, "angle", 0.5), 1.0)  # reached by the cheapest
        self.assertIsNone(speed_vs_error.time_for(pts, "angle", 1e-4))     # below the finest
        f = {"angle": 25.0, "layer": 0.01, "profile": {"depth_m": [0, 0.005, 0.01], "u_parallel_m_s": [0.1, 0.05, 0.0]}}
        g = {"angle": 24.0, "layer": 0.012, "profile": {"depth_m": [0, 0.005, 0.01], "u_parallel_m_s": [0.1, 0.05, 0.03]}}
        e = speed_vs_error.errors(g, f)
        self.assertAlmostEqual(e["angle"], 1.0)
        self.assertAlmostEqual(e["layer"], 0.2)
        self.assertAlmostEqual(e["profile"], math.sqrt(0.03 ** 2 / 3) / 0.1)
        self.assertEqual(speed_vs_error.errors(f, f), {"angle": 0.0, "layer": 0.0, "profile": 0.0})

    def test_bagnold_exact_surface_velocity(self):
        # docs/validation.md: 0.40894 m/s at 25 degrees, depth 10 d (team parameters)
        u = speed_vs_error.bagnold(os.path.join(ROOT, "cases", "validation", "incline.toml"), [])
        self.assertAlmostEqual(u, 0.40894, delta=5e-5)

    def test_figures_are_all_drawn(self):
        runs = os.path.join(self.tmp, "runs")
        os.makedirs(runs)
        for n in ("fill30_omega0.3", "fill30_omega4.05", "fill30_omega8.81", "fill30_omega37.06", "fill25_omega0.3",
                  "fill50_omega0.3", "fill50_omega4.05", "fill25_omega0.3_LD0.05", "fill25_omega0.3_LD0.2"):
            os.symlink(self.lbm, os.path.join(runs, n))
        out = os.path.join(self.tmp, "figs")
        r = subprocess.run(["/usr/bin/python3", os.path.join(PP, "figures.py"), runs, "--out", out],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        for k in range(1, 5):
            self.assertGreater(os.path.getsize(os.path.join(out, f"figure{k}.png")), 10000)
        with open(os.path.join(out, "figures.json")) as f:
            rec = json.load(f)
        self.assertAlmostEqual(rec["figure4"][0]["repose_angle_deg"]["mean"], 25.0, delta=0.2)
        os.remove(os.path.join(runs, "fill50_omega4.05"))
        r = subprocess.run(["/usr/bin/python3", os.path.join(PP, "figures.py"), runs, "--out", out, "--only", "3"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("fill50_omega4.05: missing", r.stderr)


if __name__ == "__main__":
    unittest.main()

"""One implementation of the measurements: drum_metrics.py on an lbm_drum run's last snapshot gives
the solver's own summary.json figures (lbm/scene/figures.hpp, drum_regime.hpp) to the precision of
the float32 VTK fields. LBM_DRUM names the executable (CTest passes it)."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "postprocess"))
import drum_metrics  # noqa: E402

EXE = os.environ.get("LBM_DRUM", os.path.join(ROOT, "build", "apps", "lbm_drum"))


class LbmAgreement(unittest.TestCase):
    def run_case(self, name, *sets):
        tmp = tempfile.mkdtemp(prefix="lbm_agree_")
        self.addCleanup(shutil.rmtree, tmp, True)
        out = os.path.join(tmp, name)
        args = [EXE, "--out", out, "--quiet", "--threads", "1"]
        for s in sets:
            args += ["--set", s]
        r = subprocess.run(args, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(os.path.join(out, "summary.json")) as f:
            return out, json.load(f)

    def compare(self, out, s):
        m = drum_metrics.metrics(out, window=True)
        self.assertAlmostEqual(m["time_s"], s["time_s"], places=6, msg="the last snapshot is the run's end")
        for k, tol in (("repose_angle_deg", 1e-4), ("flowing_layer_m", 1e-6), ("surface_velocity_max_m_s", 1e-5),
                       ("flux_balance", 1e-4)):
            if s[k] is None:
                self.assertIsNone(m[k], k)
            else:
                self.assertAlmostEqual(m[k], s[k], delta=tol * max(1.0, abs(s[k])), msg=k)
        self.assertEqual(m["regime"], s["regime"])
        for k in ("surface_shape", "wall_coverage"):
            self.assertAlmostEqual(m["regime_figures"][k], s["regime_figures"][k], delta=1e-4, msg=k)
        self.assertAlmostEqual(m["regime_figures"]["co_rotating"], s["regime_figures"]["co_rotating"], delta=0.01)
        return m

    def test_rolling_periodic_drum(self):
        out, s = self.run_case("rolling", "numerics.cells_across=32", "run.end_time=3", "run.output_interval=0.5")
        m = self.compare(out, s)
        # 3 s from an impulsive start: the angle still swings (0 to 25 degrees in the window)
        self.assertEqual(m["regime"], "slumping")
        self.assertGreater(m["window"]["repose_angle_deg"]["max"] - m["window"]["repose_angle_deg"]["min"], 3.0)

    def test_drum_with_end_walls(self):
        out, s = self.run_case("walls", "numerics.cells_across=32", "drum.axial=\"walls\"", "drum.length=0.02",
                               "run.end_time=2", "run.output_interval=0.5")
        self.compare(out, s)


if __name__ == "__main__":
    unittest.main()

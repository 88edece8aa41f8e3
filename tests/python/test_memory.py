"""Peak memory of a 200 x 200 x 40 drum run: lbm_drum reports the size of its fields at
start-up and its peak resident set in summary.json; the peak must stay within 1.4 x the fields
(double precision, the default case at 196 cells across and 40 cells axially, a few steps with two
snapshots and a checkpoint, which are the run's largest transient allocations: the checkpoint
rearranges the populations in place with one direction's array of scratch). Measured: 1.37 x, the
fields 354 MB and about 130 MB of snapshot arrays, scratch and the program itself). LBM_DRUM names
the executable (CTest passes it)."""
import json
import os
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
EXE = os.environ.get("LBM_DRUM", os.path.join(ROOT, "build", "apps", "lbm_drum"))


class PeakMemory(unittest.TestCase):
    def test_drum_200x200x40_within_1_4_of_its_fields(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run")
            r = subprocess.run([EXE, "--out", out, "--set", "numerics.cells_across=196", "--set",
                                "drum.length=0.0408", "--set", "run.end_time=0.0016", "--set",
                                "run.output_interval=0.0008"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("cells 200 x 200 x 40", r.stdout)
            self.assertIn("memory: fields", r.stdout)
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            self.assertTrue(os.listdir(os.path.join(out, "checkpoint")))
        fields, peak = s["field_bytes"], s["peak_resident_bytes"]
        # One population set of 19 doubles (streamed in place) is most of it.
        self.assertGreater(fields, 19 * 8 * 200 * 200 * 40)
        self.assertLess(peak, 1.4 * fields, f"peak {peak / 1e6:.1f} MB, fields {fields / 1e6:.1f} MB")
        print(f"peak {peak / 1e6:.1f} MB = {peak / fields:.3f} x the fields ({fields / 1e6:.1f} MB)")


if __name__ == "__main__":
    unittest.main()

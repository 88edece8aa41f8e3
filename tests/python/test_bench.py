"""lbm_bench runs and writes its documented JSON (a smoke test on a tiny box: no speed is asserted,
speed is measured by the benchmark itself, and its derived figures are not recomputed here, which
would only restate its code: each is checked to be present and in its physical range).
LBM_BENCH names the executable (CTest passes it)."""
import json
import os
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
EXE = os.environ.get("LBM_BENCH", os.path.join(ROOT, "build", "apps", "lbm_bench"))


class Bench(unittest.TestCase):
    def test_json_of_the_contract(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bench.json")
            r = subprocess.run([EXE, "--size", "8", "--repeat", "1", "--triad-mib", "4", "--threads", "1", "--json", out,
                                "--model", "trt"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            r = subprocess.run([EXE, "--size", "8", "--repeat", "1", "--triad-mib", "4", "--threads", "1", "--json", out,
                                "--model", "trt_mu_i"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(out) as f:
                j = json.load(f)
        self.assertGreater(j["stream_triad_gb_s"], 0)
        self.assertEqual(j["threads"], 1)
        names = {(k["name"], k["precision"]) for k in j["kernels"]}
        # The memory-only kernel comes with each single-phase kernel, on the same box.
        self.assertEqual(names, {(n, p) for n in ("memory", "trt_mu_i") for p in ("double", "float")})
        for k in j["kernels"]:
            self.assertEqual(k["cells"], 8 ** 3)
            self.assertGreater(k["mlups"], 0)
            self.assertFalse(k["in_cache"])
            # At least the 19 populations read and written once.
            self.assertGreaterEqual(k["bytes_per_cell"], 2 * 19 * (8 if k["precision"] == "double" else 4))
            self.assertGreater(k["roofline_fraction"], 0)
            # A kernel's fraction of the memory-only kernel is given, and the memory kernel's own is not.
            self.assertEqual("memory_fraction" in k, k["name"] == "trt_mu_i")
            if k["name"] == "trt_mu_i":
                self.assertGreater(k["memory_fraction"], 0)

    def test_in_cache(self):
        """--in-cache: memory, trt and trt_mu_i again on the 192 x 8 x 8 box the caches hold, each kernel
        with its fraction of the memory-only kernel on that box. lbm_bench exits 1 if the memory-only
        kernel does not stream as the AA pattern does (checked before it is timed)."""
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bench.json")
            r = subprocess.run([EXE, "--size", "8", "--repeat", "1", "--triad-mib", "4", "--threads", "1",
                                "--precision", "float", "--model", "memory", "--in-cache", "--json", out],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(out) as f:
                j = json.load(f)
        cached = [k for k in j["kernels"] if k["in_cache"]]
        self.assertEqual({k["name"] for k in cached}, {"memory", "trt", "trt_mu_i"})
        for k in cached:
            self.assertEqual(k["cells"], 192 * 8 * 8)
            self.assertEqual("memory_fraction" in k, k["name"] != "memory")
        self.assertEqual([k["name"] for k in j["kernels"] if not k["in_cache"]], ["memory"])

    def test_drum_model(self):
        """--model drum: the single-phase mu(I) kernel and the free-surface drum on the same box, the
        drum's time per step against the budget (fill + 0.2) x the single-phase step."""
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bench.json")
            r = subprocess.run([EXE, "--size", "36", "--length", "4", "--repeat", "1", "--triad-mib", "4", "--threads",
                                "1", "--precision", "double", "--model", "drum", "--json", out],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(out) as f:
                j = json.load(f)
        k = {x["name"]: x for x in j["kernels"]}
        self.assertEqual(set(k), {"trt_mu_i", "drum"})
        self.assertEqual(k["drum"]["cells"], k["trt_mu_i"]["cells"])
        self.assertEqual(k["drum"]["cells"], 36 * 36 * 4)
        self.assertLess(k["drum"]["mflups"], k["drum"]["mlups"])  # only the liquid is updated
        self.assertGreater(k["drum"]["mflups"], 0)
        self.assertGreater(k["drum"]["drum_budget_fraction"], 0)

    def test_colour_gradient_model(self):
        """--model colour_gradient and cg_ratio10: the two-phase model on the same periodic box, at
        density ratios 1 and 10, both precisions."""
        bytes_by_model = {}
        for model in ("colour_gradient", "cg_ratio10"):
            with tempfile.TemporaryDirectory() as tmp:
                out = os.path.join(tmp, "bench.json")
                r = subprocess.run([EXE, "--size", "12", "--repeat", "1", "--triad-mib", "4", "--threads", "1",
                                    "--model", model, "--json", out], capture_output=True, text=True)
                self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
                with open(out) as f:
                    j = json.load(f)
            self.assertEqual({(k["name"], k["precision"]) for k in j["kernels"]},
                             {(model, p) for p in ("double", "float")})
            for k in j["kernels"]:
                self.assertEqual(k["cells"], 12 ** 3)
                self.assertGreater(k["mlups"], 0)
                size = 8 if k["precision"] == "double" else 4
                # Two colours' populations on two lattices, read and written.
                self.assertGreaterEqual(k["bytes_per_cell"], 4 * 2 * 19 * size)
                bytes_by_model.setdefault(k["precision"], {})[model] = k["bytes_per_cell"]
        # The density ratio moves more: its gradients of rho_R and rho_B.
        for precision, b in bytes_by_model.items():
            self.assertGreater(b["cg_ratio10"], b["colour_gradient"], precision)

    def test_bad_option_is_refused(self):
        r = subprocess.run([EXE, "--precision", "half"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("half", r.stderr)


if __name__ == "__main__":
    unittest.main()

#!/usr/bin/python3
"""A run that meets a full disk, and one whose output directory cannot be written
(docs/reliability.md). It needs to mount a small tmpfs: as root it does so directly, otherwise it
re-runs itself in a user and mount namespace (unshare -rm); where neither works it exits 77,
which CTest reports as skipped.

    disk_full.py full       the drum runs out of space: exit 4, a message naming the file and the
                            reason, the last good checkpoint kept and loadable, no temporary left,
                            the .pvd and summary.json readable; with room again, --restart ends bit
                            for bit as the run that had room throughout
    disk_full.py readonly   --out on a read-only file system: exit 4, a message naming the
                            directory and the reason, nothing written

LBM_DRUM names the binary.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from outputs import arrays, check, newest

DRUM = os.environ.get("LBM_DRUM", "lbm_drum")
CASE = ["--set", "numerics.cells_across=32", "--set", "run.end_time=3", "--set", "run.output_interval=0.1",
        "--set", "run.checkpoint_interval=0.5", "--quiet"]
SKIP = 77


def lbm(*args):
    r = subprocess.run([DRUM, *CASE, *args], capture_output=True, text=True, timeout=600)
    print(f"$ lbm_drum {' '.join(args)}\nexit {r.returncode}\n{r.stderr}", end="")
    return r


def mount(point, options):
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(point)], capture_output=True, text=True)
    if r.returncode:
        print(r.stderr)
    return r.returncode == 0


def size(path):
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())






def full(tmp, problems):
    whole = tmp / "whole"
    if lbm("--out", str(whole)).returncode != 0:
        problems.append("the run with room did not end")
        return
    # Room for the first checkpoint, not for the second.
    limit = int(0.6 * size(whole))
    point = tmp / "small_disk"
    point.mkdir()
    if not mount(point, f"size={limit}"):
        raise SystemExit(SKIP)
    try:
        out = point / "out"
        r = lbm("--out", str(out))
        check(r.returncode == 4, f"exit 4 on a full disk (got {r.returncode})", problems)
        check("No space left on device" in r.stderr and str(out) in r.stderr, "the message names the file and the reason",
              problems)
        check("--restart" in r.stderr, "the message says how to continue", problems)
        check(not list(out.rglob("*.tmp")), "no temporary file is left", problems)
        summary = json.loads((out / "summary.json").read_text())
        check(summary["status"] == "failed", "summary.json is readable, status 'failed'", problems)
        ET.parse(out / "drum.pvd")
        kept = sorted((out / "checkpoint").glob("*.h5"))
        check(len(kept) >= 1, f"a checkpoint is kept ({[p.name for p in kept]})", problems)
        if not kept:
            return
        last = arrays(kept[-1])
        check(0 < last["step"] < summary["steps"], f"the kept checkpoint (step {last['step']:.0f}) loads", problems)
        check(str(kept[-1]) in r.stderr, "the message names the last good checkpoint", problems)
        # With room again, the run continues from it and ends as the one that had room throughout.
        subprocess.run(["mount", "-o", f"remount,size={4 * size(whole)}", str(point)], check=True)
        r = lbm("--restart", str(kept[-1]))
        check(r.returncode == 0, "the restart with room ends", problems)
        a = arrays(newest(whole))
        b = arrays(newest(out))
        same = a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
        check(same, "its final fields equal the uninterrupted run's bit for bit", problems)
    finally:
        subprocess.run(["umount", str(point)])


def readonly(tmp, problems):
    point = tmp / "readonly"
    point.mkdir()
    if not mount(point, "size=1m,ro"):
        raise SystemExit(SKIP)
    try:
        r = lbm("--out", str(point / "out"))
        check(r.returncode == 4, f"exit 4 (got {r.returncode})", problems)
        check(str(point / "out") in r.stderr and "Read-only file system" in r.stderr,
              "the message names the directory and the reason", problems)
        check(not any(point.iterdir()), "nothing was written", problems)
    finally:
        subprocess.run(["umount", str(point)])


def main():
    if len(sys.argv) != 2 or sys.argv[1] not in ("full", "readonly"):
        sys.exit(__doc__)
    if os.geteuid() != 0 and not os.environ.get("LBM_IN_NAMESPACE"):
        if not shutil.which("unshare"):
            sys.exit(SKIP)
        env = dict(os.environ, LBM_IN_NAMESPACE="1")
        r = subprocess.run(["unshare", "-rm", sys.executable, *sys.argv], env=env)
        sys.exit(r.returncode)
    problems = []
    with tempfile.TemporaryDirectory(prefix="lbm_disk_") as tmp:
        {"full": full, "readonly": readonly}[sys.argv[1]](Path(tmp), problems)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()

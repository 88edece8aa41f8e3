#!/usr/bin/python3
"""Judges a numerical change on the stability suite's cases by an ensemble, not by single runs.

The largest density excursion of a free-surface drum is the extreme of rare, brief surface spikes:
a change of rounding alone (a different but equivalent order of operations) moved it from 0.16 to
0.05 in one rolling drum, and a 2 % change of dt moves a fast drum between blowing up and running
to its end (docs/stability.md). So each case is run at three time steps (dt x 0.97, 1 and 1.03:
numerics.mach_max and numerics.compressibility scaled so that both limits on dt move; "auto" is
read as the Mach number it chose) and two resolutions (numerics.cells_across + 0 and + 2), six runs per case, and
the table gives, per case, how many blew up, how many ended in the expected regime, and the median
and largest excursion over the bulk and over all liquid cells, as multiples of the printed budget.

    ensemble.py TAG [--set key=value ...] [--mach M] [--cases a,b,...] [--work DIR] [--jobs N] [--expect-all]
    ensemble.py --compare TAG,TAG,... [--work DIR]

Every case that runs, except long_run unless --cases names it: 96 runs, about 3 min on 2 cores.
The --set options are passed to every run (e.g. --set numerics.tau_bulk=1); TAG names the variant
in the output. Prints a Markdown table and writes it, with every run's figures, to
DIR/TAG.md and DIR/TAG.json (DIR: build/stability/ensemble). --compare prints one row per earlier
ensemble from those files: its totals and the largest excursion over all cells and over the bulk,
as multiples of the budget, in the slow (Fr < 0.5) and the fast cases. With --expect-all the exit
status is 1 unless every run ends (none blew up) in its case's expected regime. Runs on
/usr/bin/python3.
"""
import argparse
import concurrent.futures
import json
import os
import shutil
import statistics
import subprocess
import sys
import tomllib
from pathlib import Path

from stability_suite import CASES, ROOT, expectations
SCALES = (0.97, 1.0, 1.03)  # of dt (scaled_time_step)
REFINES = (0, 2)  # added to numerics.cells_across
# What a case file leaves unset comes from the default case (embedded in lbm_drum).
DEFAULTS = tomllib.loads((ROOT / "cases" / "default.toml").read_text())["numerics"]
LONG = {"long_run"}  # 20 revolutions of the rolling quick case: only when named in --cases


def case_files():
    """The suite's cases that run (a refused case has no ensemble), in expectations.toml order."""
    out = {}
    for name, e in expectations().items():
        if "refused" in e["status"].values():
            continue
        out[e.get("file", name)] = e
    return out


def derived(case_file, extra, out, binary):
    """The Mach number and the compressibility budget of a case as lbm_drum resolves it (a run of
    one step in `out`): numerics.mach_max = "auto" reads as the Mach number it chose."""
    cmd = [binary, str(case_file), "--quiet", "--threads", "1", "--out", str(out), "--overwrite",
           "--set", "run.end_time=1e-9", "--set", "run.output_interval=1e-9", "--set", "output.vtk=false"] + extra
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"ensemble: {' '.join(cmd)} exited {p.returncode}:\n{p.stderr[-2000:]}")
    resolved = tomllib.loads((Path(out) / "case.resolved.toml").read_text())
    shutil.rmtree(out, ignore_errors=True)
    return float(resolved["derived"]["mach"]), float(resolved["numerics"]["compressibility"])


def scaled_time_step(mach, eps, scale):
    """--set options that make dt `scale` times the case's: dt is the smaller of the Mach limit's
    (proportional to mach_max) and the compressibility budget's (to its square root), so both
    are scaled, and the budget with them."""
    return ["--set", f"numerics.mach_max={mach * scale!r}", "--set", f"numerics.compressibility={eps * scale**2!r}"]


def run_one(case, scale, refine, sets, work, binary, mach=None):
    cfg = DEFAULTS | tomllib.loads((CASES / f"{case}.toml").read_text()).get("numerics", {})
    if mach:
        cfg["mach_max"] = mach
    out = Path(work) / f"{case}.m{scale}.n{refine}"
    if out.exists():
        shutil.rmtree(out)
    extra = ["--set", f"numerics.cells_across={cfg['cells_across'] + refine}"] if refine else []
    for s in sets:
        extra += ["--set", s]
    mach, eps = derived(CASES / f"{case}.toml", extra, Path(work) / f"{case}.m{scale}.n{refine}.mach", binary)
    if cfg["mach_max"] != "auto":
        mach = cfg["mach_max"]  # the case's own (or --mach): perturbed as it is
    cmd = [binary, str(CASES / f"{case}.toml"), "--quiet", "--threads", "1", "--out", str(out)] + extra + \
        scaled_time_step(mach, eps, scale)
    p = subprocess.run(cmd, capture_output=True, text=True)
    summary = None
    if (out / "summary.json").exists():
        summary = json.loads((out / "summary.json").read_text())
    if p.returncode not in (0, 3):
        sys.exit(f"ensemble: {' '.join(cmd)} exited {p.returncode}:\n{p.stderr[-2000:]}")
    st = (summary or {}).get("stability", {})
    lattice = (summary or {}).get("lattice", {})
    shutil.rmtree(out, ignore_errors=True)  # the figures are kept below; the fields are not needed
    return {"case": case, "mach_scale": scale, "refine": refine, "exit": p.returncode,
            "regime": (summary or {}).get("regime"), "budget": st.get("density_excursion_limit"),
            "excursion": st.get("density_excursion_max"), "bulk_excursion": st.get("bulk_density_excursion_max"),
            "mach": lattice.get("mach_max"), "bulk_mach": st.get("bulk_mach_max"), "sound": st.get("sound")}


FAST = {"impulsive_8.81", "impulsive_37.06", "centrifuging_fill0.3", "centrifuging_fill0.5", "cataracting",
        "mach_0.14"}  # Fr >= 0.5


def compare(tags, work):
    lines = ["| variant | blew up | expected regime | bulk inside the budget | sound | largest excursion / budget, "
             "slow cases: all cells (bulk) | fast cases: all cells (bulk) |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for tag in tags:
        d = json.loads((Path(work) / f"{tag}.json").read_text())
        t = d["totals"]
        ended = [r for r in d["runs"] if r["exit"] == 0]

        def worst(fast, key):
            v = [r[key] / r["budget"] for r in ended if (r["case"] in FAST) == fast]
            return f"{max(v):.2f}" if v else "-"

        name = f"`{tag}`" + (f" ({', '.join(d['sets'])})" if d["sets"] else "")
        lines.append(f"| {name} | {t['blew_up']} | {t['regime']} | {t['bulk_sound']} | {t['sound']} | "
                     f"{worst(False, 'excursion')} ({worst(False, 'bulk_excursion')}) | "
                     f"{worst(True, 'excursion')} ({worst(True, 'bulk_excursion')}) |")
    print("\n".join(lines))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    if "--compare" in sys.argv:
        ap.add_argument("--compare", required=True)
        ap.add_argument("--work", default=str(ROOT / "build" / "stability" / "ensemble"))
        a = ap.parse_args()
        return compare(a.compare.split(","), a.work)
    ap.add_argument("tag")
    ap.add_argument("--set", action="append", default=[], dest="sets", metavar="key=value")
    ap.add_argument("--cases", default="")
    ap.add_argument("--work", default=str(ROOT / "build" / "stability" / "ensemble"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--expect-all", action="store_true",
                    help="exit 1 unless every run ends in its case's expected regime")
    ap.add_argument("--mach", type=float, default=None,
                    help="numerics.mach_max to perturb instead of the case's (a smaller dt for every case)")
    a = ap.parse_args()
    files = case_files()
    chosen = [c for c in a.cases.split(",") if c] or [c for c in files if c not in LONG]
    for c in chosen:
        if c not in files:
            sys.exit(f"ensemble: unknown case '{c}'; accepted: {', '.join(files)}")
    work = Path(a.work) / a.tag
    work.mkdir(parents=True, exist_ok=True)
    binary = os.environ.get("LBM_DRUM", str(ROOT / "build" / "apps" / "lbm_drum"))
    jobs = [(c, s, r) for c in chosen for s in SCALES for r in REFINES]
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
        runs = list(ex.map(lambda j: run_one(*j, a.sets, work, binary, a.mach), jobs))

    def fmt(v):
        return f"{v:.2f}" if v is not None else "-"

    lines = [f"ensemble `{a.tag}`" + (f" ({', '.join(a.sets)})" if a.sets else " (the defaults)") +
             (f", mach_max {a.mach}" if a.mach else "") +
             f": {len(SCALES) * len(REFINES)} runs per case (dt x {SCALES}, cells_across + {REFINES})", "",
             "| case | blew up | expected regime | bulk excursion / budget, median (max) | "
             "all cells / budget, median (max) | bulk inside the budget |",
             "| --- | --- | --- | --- | --- | --- |"]
    totals = {"runs": 0, "blew_up": 0, "regime": 0, "bulk_sound": 0, "sound": 0}
    for c in chosen:
        rs = [r for r in runs if r["case"] == c]
        ended = [r for r in rs if r["exit"] == 0]
        want = files[c].get("regime")
        allowed = want if isinstance(want, list) else [want]
        regime = sum(1 for r in ended if want is None or r["regime"] in allowed)
        bulk = [r["bulk_excursion"] / r["budget"] for r in ended]
        allc = [r["excursion"] / r["budget"] for r in ended]
        bulk_sound = sum(1 for r in ended if r["bulk_excursion"] <= r["budget"] and r["bulk_mach"] < 0.3)
        totals["runs"] += len(rs)
        totals["blew_up"] += len(rs) - len(ended)
        totals["regime"] += regime
        totals["bulk_sound"] += bulk_sound
        totals["sound"] += sum(1 for r in ended if r["sound"])
        med = lambda v: f"{fmt(statistics.median(v))} ({fmt(max(v))})" if v else "-"
        lines.append(f"| `{c}` | {len(rs) - len(ended)} | {regime} | {med(bulk)} | {med(allc)} | {bulk_sound} |")
    lines += ["", f"in all: {totals['runs']} runs, {totals['blew_up']} blew up (caught), {totals['regime']} ended in "
              f"the expected regime, {totals['bulk_sound']} kept the bulk inside the budget, {totals['sound']} sound"]
    text = "\n".join(lines) + "\n"
    print(text)
    (Path(a.work) / f"{a.tag}.md").write_text(text)
    (Path(a.work) / f"{a.tag}.json").write_text(json.dumps({"sets": a.sets, "totals": totals, "runs": runs}, indent=1))
    if a.expect_all and (totals["blew_up"] or totals["regime"] != totals["runs"]):
        print(f"ensemble: expected every run to end in its regime: {totals['blew_up']} blew up, "
              f"{totals['runs'] - totals['regime']} of {totals['runs']} not in the expected regime", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

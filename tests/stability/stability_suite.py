#!/usr/bin/python3
"""The stability suite: runs one case of cases/stability/ in one precision and checks it against
cases/stability/expectations.toml (the state the case is in, and its outcome), or writes the
table of docs/stability.md from the records of earlier runs.

    stability_suite.py run NAME PRECISION --work DIR     (one CTest test: exit 0 if as expected)
    stability_suite.py table --work DIR                  (the markdown table of every record)

LBM_DRUM names the lbm_drum binary. Each run leaves DIR/NAME.PRECISION.json, the record that the
table is made of. Checks common to every case that runs to its end: no non-finite value (status
"ok"), relative mass drift below 1e-10 (double) or 1e-6 (float), the stability block of
summary.json, the outcome within its stated range and the regime; then soundness (Mach below 0.3
and the density excursion below the budget lbm_drum printed) decides "sound" or "unsound".
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "cases" / "stability"
DRIFT_BOUND = {"double": 1e-10, "float": 1e-6}


def expectations():
    with open(CASES / "expectations.toml", "rb") as f:
        return tomllib.load(f)


def lookup(summary, dotted):
    v = summary
    for part in dotted.split("."):
        v = v.get(part) if isinstance(v, dict) else None
    return v


def run_case(name, precision, work):
    exp = expectations()[name]
    case = CASES / (exp.get("file", name) + ".toml")
    out = Path(work) / f"{name}.{precision}"
    if out.exists():
        shutil.rmtree(out)
    cmd = [os.environ.get("LBM_DRUM", str(ROOT / "build" / "apps" / "lbm_drum")), str(case), "--quiet", "--threads",
           "1", "--out", str(out), "--set", f"numerics.precision={precision}"]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    problems = []
    summary = {}
    if (out / "summary.json").exists():
        summary = json.loads((out / "summary.json").read_text())
    if p.returncode == 2:
        state = "refused"
        if exp.get("refusal", "\0") not in p.stderr:
            problems.append(f"the refusal does not say '{exp.get('refusal')}': {p.stderr.strip()}")
        if out.exists():
            problems.append(f"a refused case wrote {out}")
    elif p.returncode == 3:
        state = "unstable"
        msg = summary.get("message", "")
        for part in ("numerical instability at step", "in cell (", "Likely cause:", "Fix:"):
            if part not in msg or part not in p.stderr:
                problems.append(f"the instability message lacks '{part}': {msg}")
        if summary.get("status") != "unstable":
            problems.append(f"summary.json status {summary.get('status')}, not unstable")
        if not (out / "vtk" / "unstable.vti").exists():
            problems.append("no diagnostic snapshot vtk/unstable.vti")
    elif p.returncode == 0:
        st = summary.get("stability")
        if st is None:
            problems.append("summary.json has no stability block")
            st = {}
        state = "sound" if st.get("sound") else "unsound"
        if summary.get("status") != "ok":
            problems.append(f"status {summary.get('status')}")
        drift = summary.get("mass_drift_rel")
        if drift is None or not drift < DRIFT_BOUND[precision]:
            problems.append(f"mass drift {drift} not below {DRIFT_BOUND[precision]}")
        if "regime" in exp:
            allowed = exp["regime"] if isinstance(exp["regime"], list) else [exp["regime"]]
            if summary.get("regime") not in allowed:
                problems.append(f"regime {summary.get('regime')}, expected {' or '.join(allowed)}")
        for key, (lo, hi) in exp.get("outcome", {}).items():
            v = lookup(summary, key)
            if v is None or not lo <= v <= hi:
                problems.append(f"{key} = {v} outside [{lo}, {hi}]")
        if state == "unsound" and "not sound" not in p.stderr:
            problems.append("an unsound run did not warn")
    else:
        state = f"exit {p.returncode}"
        problems.append(p.stderr.strip()[-2000:])
    expected = exp["status"][precision]
    allowed = expected if isinstance(expected, list) else [expected]  # a list: a case on the edge
    if state not in allowed:
        problems.append(f"state {state}, expected {' or '.join(allowed)}: if this is progress, update "
                        "cases/stability/expectations.toml and docs/stability.md")
    st = summary.get("stability", {})
    lat = summary.get("lattice", {})
    record = {
        "name": name, "file": exp.get("file", name), "what": exp["what"], "precision": precision, "state": state,
        "expected": expected, "problems": problems, "wall_s": wall, "exit": p.returncode,
        "tau_min": lat.get("tau_min"), "tau_max": lat.get("tau_max"), "mach_max": lat.get("mach_max"),
        "froude": summary.get("froude"), "drift": summary.get("mass_drift_rel"),
        "excursion": st.get("density_excursion_max"), "budget": st.get("density_excursion_limit"),
        "bulk_mach": st.get("bulk_mach_max"), "bulk_excursion": st.get("bulk_density_excursion_max"),
        "regime": summary.get("regime"), "flicker": lookup(summary, "interface.flicker_fraction"),
        "stranded": lookup(summary, "interface.stranded_max"),
        "outcome": {k: lookup(summary, k) for k in exp.get("outcome", {})},
        "message": summary.get("message", p.stderr.strip() if p.returncode == 2 else ""),
    }
    Path(work).mkdir(parents=True, exist_ok=True)
    (Path(work) / f"{name}.{precision}.json").write_text(json.dumps(record, indent=1))
    print(json.dumps(record, indent=1))
    for pr in problems:
        print("PROBLEM:", pr, file=sys.stderr)
    return 0 if not problems else 1


def fmt(v, spec):
    return "" if v is None else format(v, spec)


def table(work):
    recs = {}
    for f in sorted(Path(work).glob("*.json")):
        r = json.loads(f.read_text())
        recs[(r["name"], r["precision"])] = r
    lines = ["| case | precision | tau range | Fr | state | max Mach (bulk) | density excursion (bulk) / budget | "
             "drift | outcome | flicker, strands | wall s |", "|" + " --- |" * 11]
    for name in expectations():
        for prec in ("double", "float"):
            r = recs.get((name, prec))
            if r is None:
                continue
            tau = f"{fmt(r['tau_min'], '.4g')}-{fmt(r['tau_max'], '.4g')}" if r["tau_min"] else ""
            out = ", ".join(f"{k.split('.')[-1]} {fmt(v, '.4g')}" for k, v in r["outcome"].items())
            if r["regime"]:
                out = (out + ", " if out else "") + r["regime"]
            if r["state"] in ("unstable", "refused"):
                r["message"] = r["message"].replace(str(ROOT) + "/", "")
                out = r["message"][:160].replace("|", "/") + ("..." if len(r["message"]) > 160 else "")
            lines.append(
                f"| `{r['file']}` | {prec} | {tau} | {fmt(r['froude'], '.3g')} | {r['state']} | "
                f"{fmt(r['mach_max'], '.3f')} ({fmt(r['bulk_mach'], '.3f')}) | "
                f"{fmt(r['excursion'], '.3f')} ({fmt(r['bulk_excursion'], '.3f')}) / {fmt(r['budget'], '.3f')} | "
                f"{fmt(r['drift'], '.1e')} | {out} | {fmt(r['flicker'], '.2f')}, {fmt(r['stranded'], 'd')} | "
                f"{r['wall_s']:.1f} |")
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("name")
    r.add_argument("precision", choices=["double", "float"])
    r.add_argument("--work", required=True)
    t = sub.add_parser("table")
    t.add_argument("--work", required=True)
    sub.add_parser("list")
    a = ap.parse_args()
    if a.cmd == "run":
        return run_case(a.name, a.precision, a.work)
    if a.cmd == "table":
        return table(a.work)
    print("\n".join(expectations()))
    return 0


if __name__ == "__main__":
    sys.exit(main())

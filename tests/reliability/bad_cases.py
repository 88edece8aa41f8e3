#!/usr/bin/python3
"""The bad-input corpus (tests/bad_cases/, docs/reliability.md): every entry of
tests/bad_cases/expected.toml runs lbm_drum on a bad case file or a bad command line and checks
that it exits with the expected status, with one message holding every expected fragment, and
that nothing was written: the scratch directory the run was started in (and its --out inside
it) is byte for byte what it was before, and so is the case file.

    bad_cases.py list         the entry names (one CTest test each)
    bad_cases.py run NAME     run one entry; exit 0 when it holds
    bad_cases.py show [NAME]  print what lbm_drum says for each entry (to write expected.toml)

An entry:  [name]  file = "name.toml" (default; "" for none), args = [...] (after the file;
{corpus} is tests/bad_cases, {scratch} the run's scratch directory), exit = 2,
message = ["fragment", ...] ({file} is the case file's path, {corpus} as above),
setup = "existing_output" (an --out that already holds a file). Every message must start with
"lbm_drum: ". LBM_DRUM names the binary.
"""
import hashlib
import os
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

CORPUS = Path(__file__).resolve().parents[1] / "bad_cases"


def entries():
    with open(CORPUS / "expected.toml", "rb") as f:
        return tomllib.load(f)


def tree(root):
    """Every file (by its content hash) and directory under root."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
    return out


def prepare(entry, scratch):
    """The entry's set-up, made before the snapshot that the run must leave as it is."""
    setup = entry.get("setup")
    if setup == "existing_output":
        (scratch / "out").mkdir()
        (scratch / "out" / "earlier_run.txt").write_text("a result that must survive\n")
    elif setup:
        raise SystemExit(f"unknown setup {setup!r}")


def launch(name, entry, scratch):
    file = entry.get("file", name + ".toml")
    case = str(CORPUS / file) if file else ""
    subst = {"corpus": str(CORPUS), "scratch": str(scratch)}
    args = [a.format(**subst) for a in entry.get("args", [])]
    cmd = [os.environ.get("LBM_DRUM", "lbm_drum")] + ([case] if case else []) + args
    if "--out" not in args:
        cmd += ["--out", str(scratch / "out")]
    r = subprocess.run(cmd, cwd=scratch, capture_output=True, text=True, errors="replace", timeout=120)
    return case, cmd, r


def run(name):
    entry = entries()[name]
    file = entry.get("file", name + ".toml")
    case_before = (CORPUS / file).read_bytes() if file else None
    problems = []
    with tempfile.TemporaryDirectory(prefix="lbm_bad_case_") as tmp:
        scratch = Path(tmp)
        prepare(entry, scratch)
        before = tree(scratch)
        case, cmd, r = launch(name, entry, scratch)
        after = tree(scratch)
    print("$", " ".join(cmd))
    print(f"exit {r.returncode}")
    print(r.stderr, end="")
    if r.stdout.strip():
        print("stdout:", r.stdout, end="")
    expected_exit = entry.get("exit", 2)
    if r.returncode != expected_exit:
        problems.append(f"exit status {r.returncode}, expected {expected_exit}")
    for fragment in entry["message"]:
        fragment = fragment.replace("{file}", case).replace("{corpus}", str(CORPUS))
        if fragment not in r.stderr:
            problems.append(f"the message lacks {fragment!r}")
    if not r.stderr.startswith("lbm_drum: "):
        problems.append("the message does not start with 'lbm_drum: '")
    if after != before:
        changed = sorted(set(after.items()) ^ set(before.items()))
        problems.append(f"the run wrote or changed files: {changed}")
    if case_before is not None and (CORPUS / file).read_bytes() != case_before:
        problems.append("the case file was changed")
    for p in problems:
        print("FAILED:", p)
    return 1 if problems else 0


def show(names):
    for name in names:
        entry = entries()[name]
        with tempfile.TemporaryDirectory(prefix="lbm_bad_case_") as tmp:
            prepare(entry, Path(tmp))
            _, _, r = launch(name, entry, Path(tmp))
        print(f"== {name}: exit {r.returncode}\n{r.stderr}")


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == "list":
        print("\n".join(entries()))
    elif len(sys.argv) == 3 and sys.argv[1] == "run":
        sys.exit(run(sys.argv[2]))
    elif len(sys.argv) >= 2 and sys.argv[1] == "show":
        show(sys.argv[2:] or list(entries()))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()

"""What the reliability scripts (disk_full.py, interrupt.py) share: reading an lbm_drum checkpoint
back with h5py, its newest checkpoint, and one checked statement."""
import h5py


def arrays(checkpoint):
    """Every array of a checkpoint by group/name, and its step; refuses a file that is not one."""
    out = {}
    with h5py.File(checkpoint, "r") as f:
        assert f.attrs["magic"] in ("lbm_drum checkpoint", b"lbm_drum checkpoint"), checkpoint
        for group in f.values():
            for name, data in group.items():
                out[f"{group.name}/{name}"] = data[()]
        out["step"] = f.attrs["step"]
    return out


def newest(out):
    """The newest checkpoint of the output directory `out` (a Path)."""
    return sorted((out / "checkpoint").glob("*.h5"))[-1]


def check(ok, what, problems):
    """Prints the statement as it holds or fails; a failure is kept in `problems`."""
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        problems.append(what)

"""An lbm_drum case as Python sees it: cases/default.toml with the case file's keys and --set
overrides on top, as lbm_drum resolves it (without lbm_drum's range checks: those stay in
lbm_drum, which is the authority on what a case may hold). Unknown sections and keys are refused."""
import os
import tomllib

DEFAULT_CASE = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "cases",
                                             "default.toml"))


class CaseError(Exception):
    """A case file or --set that cannot be read; the message names the file or option and the key."""


def _value(text):
    """A --set value as TOML would read it; a bare word is a string (as lbm_drum takes it)."""
    if text.isidentifier():
        return text
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        raise CaseError(f"{text!r} is not a TOML value") from None


def load(path, sets=()):
    """The resolved case as a dict of sections."""
    with open(DEFAULT_CASE, "rb") as f:
        case = tomllib.load(f)
    try:
        with open(path, "rb") as f:
            user = tomllib.load(f)
    except OSError as e:
        raise CaseError(f"{path}: cannot read ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise CaseError(f"{path}: {e}") from None
    for sec, keys in user.items():
        if sec not in case or not isinstance(keys, dict):
            raise CaseError(f"{path}: unknown section [{sec}] (accepted: {', '.join(sorted(case))})")
        for k, v in keys.items():
            if k not in case[sec]:
                raise CaseError(f"{path}: unknown key {sec}.{k} (accepted in [{sec}]: {', '.join(sorted(case[sec]))})")
            case[sec][k] = v
    for s in sets:
        if "=" not in s or "." not in s.split("=")[0]:
            raise CaseError(f"--set {s}: expected section.key=value")
        key, val = s.split("=", 1)
        sec, k = key.split(".", 1)
        if sec not in case or k not in case[sec]:
            raise CaseError(f"--set {s}: unknown key {key}")
        try:
            case[sec][k] = _value(val)
        except CaseError as e:
            raise CaseError(f"--set {s}: {e}") from None
    return case

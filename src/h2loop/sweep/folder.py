"""A sweep folder belongs to one sweep, and one writer at a time.

``DIR/sweep.json`` records the fingerprint of the sweep (its designs, what is kept per design) and of its
scenario (with the sweep's overrides). A later run into ``DIR`` must have the same fingerprints: it then
finishes the sweep; anything else (another sweep file, an edited scenario or range) is refused with a message,
or replaces the old sweep when asked (``--replace``), so the dataset never mixes two sweeps. ``DIR/.lock`` holds
the pid and host of the process writing; a second writer is refused while that process runs, and a lock left
by a killed process of this machine is taken over.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import socket
from pathlib import Path

from ..core.errors import H2loopError
from ..io.atomic import clean_stale, pid_alive
from ..io.outdir import check_out_dir
from ..io.results import write_json
from .designs import sweep_fingerprint

__all__ = ["claim", "RECORD", "LOCK"]

RECORD = "sweep.json"
LOCK = ".lock"
_MINE = {RECORD, LOCK, "results", "corrupt"}


def _record(spec, n_designs) -> dict:
    return {"sweep file": spec.path, "sweep": spec.text, "designs": n_designs, "varied": list(spec.vary),
            "chunk size": spec.chunk_size, "fingerprint": sweep_fingerprint(spec),
            "scenario fingerprint": spec.fingerprint}


def _is_plot(name):
    return name.endswith(".png") and name.startswith(("heatmap_", "parallel_"))


def _check_owner(out: Path, spec, replace: bool, design_keys) -> bool:
    """Whether ``out`` is this sweep's folder (True), new or empty (False); refuse anything else."""
    names = [p.name for p in out.iterdir() if p.name != LOCK]
    if not any(not n.startswith(".") for n in names):
        return False
    foreign = sorted(n for n in names if n not in _MINE and not _is_plot(n) and not n.startswith("."))
    if foreign or RECORD not in names and "results" not in names:
        raise H2loopError(f"--out {str(out)!r} holds files that are not an h2loop sweep "
                          f"({', '.join(foreign[:3]) or 'no sweep.json'}): give a new or empty folder")
    try:
        old = json.loads((out / RECORD).read_text())
    except (OSError, ValueError):
        old = {}
    same = old.get("fingerprint") == sweep_fingerprint(spec)
    if "fingerprint" not in old:  # a folder of an older h2loop: it is this sweep's when its designs are ours
        from .dataset import scan

        same = all(set(keys) <= design_keys for _, keys in scan(out)[0])
    if same:
        return True
    if replace:
        for n in names:
            if n in ("results", "corrupt"):
                shutil.rmtree(out / n)
            elif n == RECORD or _is_plot(n):
                (out / n).unlink()
        return False
    scenario_changed = old.get("scenario fingerprint") not in (None, spec.fingerprint)
    what = "its scenario or the overrides changed" if old.get("sweep") == spec.text and scenario_changed else \
        "it holds another sweep"
    raise H2loopError(f"--out {str(out)!r} belongs to another sweep ({what}: {old.get('sweep file', '?')}, "
                      f"fingerprint {old.get('fingerprint', 'none')}); its designs would mix with these: give "
                      "another --out, or --replace to discard it")


def _lock(out: Path):
    path = out / LOCK
    me = f"{os.getpid()} {socket.gethostname()}\n"
    for _ in range(3):
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            try:
                pid, host = path.read_text().split()
                pid = int(pid)
            except (OSError, ValueError):
                pid, host = -1, socket.gethostname()  # half-written or empty: its writer died at once
            if host != socket.gethostname() or pid_alive(pid):
                raise H2loopError(f"another h2loop sweep (pid {pid} on {host}) is writing into {str(out)!r}; "
                                  f"wait for it to finish (or delete {path} if that process is gone)") from None
            with contextlib.suppress(FileNotFoundError):
                path.unlink()  # stale: its writer was killed
            continue
        with os.fdopen(fd, "w") as f:
            f.write(me)
        return path
    raise H2loopError(f"cannot take the lock {path}: another process keeps replacing it")


@contextlib.contextmanager
def claim(out_dir, spec, design_keys: set, n_designs: int, replace: bool = False):
    """Hold ``out_dir`` for ``spec`` while the body runs: checked, locked, recorded; unlocked at the end.

    A folder this call made (or found empty) is removed again when the body fails before recording anything.
    """
    out = check_out_dir(out_dir)
    existed = out.exists()
    out.mkdir(parents=True, exist_ok=True)
    lock = _lock(out)
    try:
        ours = _check_owner(out, spec, replace, design_keys)
        clean_stale(out / "results")
        write_json(_record(spec, n_designs), out / RECORD)
        try:
            yield out
        except BaseException:
            if not ours and not any((out / "results").glob("part-*.parquet")):
                (out / RECORD).unlink(missing_ok=True)
                shutil.rmtree(out / "results", ignore_errors=True)
            raise
    finally:
        lock.unlink(missing_ok=True)
        if not existed and not any(out.iterdir()):
            out.rmdir()

"""Output folders: checked before any work, and a run's folder replaced as a whole.

:func:`check_out_dir` refuses, before anything is simulated, an ``--out`` that is empty, an existing file or
device (``/dev/null``), a path under a file, or a place the user cannot write (permissions, a read-only file
system). :func:`replace_folder` lets ``h2loop run`` write its results into a temporary sibling
``.NAME.<pid>-<host>-<random>.h2loop-tmp`` and move it into place only once every file is written: readers see
the old set or the new one, never a mix, and a full disk or a kill leaves the old set as it was. Temporaries of
processes that no longer run are removed on the next run into the same place.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
from pathlib import Path

from ..core.errors import H2loopError
from .atomic import _HOST, pid_alive

__all__ = ["check_out_dir", "replace_folder", "clean_stale_folders"]

_SUFFIX = ".h2loop-tmp"


def check_out_dir(out, replaceable: frozenset[str] | None = None) -> Path:
    """``out`` as a Path once it is a folder h2loop may write (existing or to be made), else an error.

    ``replaceable``: when given, an existing non-empty ``out`` may hold only these names (the files of an
    earlier run, which the new run replaces); any other file is the user's and is not overwritten.
    """
    text = str(out)
    if not text.strip():
        raise H2loopError("--out is empty: give an output folder, e.g. --out results")
    out = Path(text)
    if out.exists() and not out.is_dir():
        kind = "an existing file" if out.is_file() else "not a folder (a device, pipe or socket)"
        raise H2loopError(f"--out {text!r} is {kind}: give a folder (new or existing)")
    probe_in = out
    while not probe_in.exists():
        if probe_in.is_symlink():
            raise H2loopError(f"--out {text!r}: {str(probe_in)!r} is a broken symbolic link")
        probe_in = probe_in.parent
    if not probe_in.is_dir():
        raise H2loopError(f"--out {text!r}: {str(probe_in)!r} is a file, so no folder can be made under it")
    _check_writable(text, probe_in)
    if replaceable is not None and out.is_dir():
        here, target = Path.cwd().resolve(), out.resolve()
        if target == here or target in here.parents:
            raise H2loopError(f"--out {text!r} is the current folder (or holds it): the run replaces its output "
                              "folder whole; give a subfolder, e.g. --out out")
        other = sorted(p.name for p in out.iterdir() if p.name not in replaceable and not _temporary_of(p.name,
                                                                                                   replaceable))
        if other:
            shown = ", ".join(other[:3]) + (", ..." if len(other) > 3 else "")
            raise H2loopError(f"--out {text!r} holds files that are not an h2loop run ({shown}); the run "
                              "replaces its output folder whole: give a new or empty folder")
    return out


def _temporary_of(name: str, names) -> bool:
    """Whether ``name`` is an atomic write's temporary (``.NAME.<tag>.tmp``) of one of ``names``."""
    return name.startswith(".") and name.endswith(".tmp") and any(name.startswith(f".{n}.") for n in names)


def _check_writable(text, folder: Path):
    if not os.access(folder, os.W_OK | os.X_OK):
        raise H2loopError(f"--out {text!r}: cannot write in {str(folder)!r} (permission denied or read-only)")
    probe = folder / f".h2loop-probe.{os.getpid()}-{secrets.token_hex(4)}"
    try:
        probe.mkdir()
        probe.rmdir()
    except OSError as e:
        raise H2loopError(f"--out {text!r}: cannot write in {str(folder)!r} ({e.strerror})") from None


def _owner(name: str):
    parts = name.removesuffix(_SUFFIX).rsplit(".", 1)[-1].split("-")
    if len(parts) >= 3 and parts[0].isdigit() and parts[1] == _HOST:
        return int(parts[0])
    return None


def clean_stale_folders(out) -> list[Path]:
    """Remove the temporary siblings of ``out`` left by processes of this machine that no longer run."""
    out = Path(out)
    removed = []
    if not out.parent.is_dir():
        return removed
    for p in out.parent.glob(f".{out.name}.*{_SUFFIX}"):
        pid = _owner(p.name)
        if pid is not None and not pid_alive(pid) and p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    return removed


@contextlib.contextmanager
def replace_folder(out):
    """Yield a fresh temporary sibling of ``out``; on success it becomes ``out`` (the old one removed)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    clean_stale_folders(out)
    tag = f"{os.getpid()}-{_HOST}-{secrets.token_hex(4)}"
    tmp = out.parent / f".{out.name}.{tag}{_SUFFIX}"
    tmp.mkdir()
    try:
        yield tmp
        if out.exists():
            old = out.parent / f".{out.name}.{tag}-old{_SUFFIX}"
            os.rename(out, old)
            os.rename(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise

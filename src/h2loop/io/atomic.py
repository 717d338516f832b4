"""Atomic file writes: write under a temporary name in the same folder, then rename.

A failed or interrupted run never leaves a half-written result: readers see the old file or the new one. The
temporary is named ``.NAME.<pid>-<random>.tmp`` and created with mode 0666 less the user's umask (the mode the
final file keeps, as any file the user's tools write); one left behind by a killed process of this machine is
removed by :func:`clean_stale` on the next run.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import secrets
import socket
from pathlib import Path

__all__ = ["atomic_path", "write_text", "write_bytes", "clean_stale", "pid_alive"]


_HOST = hashlib.sha256(socket.gethostname().encode()).hexdigest()[:8]


def _temp_name(path: Path) -> Path:
    return path.parent / f".{path.name}.{os.getpid()}-{_HOST}-{secrets.token_hex(4)}.tmp"


def _owner(name: str):
    """``pid`` of the process of this machine that made temporary ``name``, or None (another machine's)."""
    parts = name.rsplit(".", 2)[-2].split("-")
    if len(parts) == 3 and parts[0].isdigit() and parts[1] == _HOST:
        return int(parts[0])
    return None


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; on success rename it to ``path``, on error delete it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temp_name(path)
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists on this machine."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by another user
        return True
    return True


def clean_stale(folder) -> list[Path]:
    """Remove the temporaries in ``folder`` left by processes that no longer run; return what was removed."""
    removed = []
    folder = Path(folder)
    if not folder.is_dir():
        return removed
    for p in folder.glob(".*.tmp"):
        pid = _owner(p.name)
        if pid is not None and not pid_alive(pid) and p.is_file():
            with contextlib.suppress(FileNotFoundError):
                p.unlink()
            removed.append(p)
    return removed

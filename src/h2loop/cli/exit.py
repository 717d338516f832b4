"""The end of an ``h2loop`` command's process: without interpreter teardown when nothing else runs in it."""

from __future__ import annotations

import os
import sys
import threading

__all__ = ["end_process"]


def end_process(status: int) -> None:
    """End the process with ``status`` without tearing the interpreter down, when nothing else runs in it.

    Freeing every module and object of a process that has imported JAX costs about 0.3 s of CPU, a fifth of a
    small ``h2loop run``; the command has closed its files by now, so only the standard streams are flushed.
    With another thread or a child process still alive the ordinary exit runs (it waits for them).
    """
    alive = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon]
    mp = sys.modules.get("multiprocessing")  # not imported: no child process of it
    if alive or (mp is not None and mp.active_children()):
        sys.exit(status)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)

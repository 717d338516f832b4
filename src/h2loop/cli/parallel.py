"""Studies in worker processes: the main job runs its studies side by side, one worker process per core.

The studies are independent (each writes only ``OUT/<study>``), so ``h2loop demo`` runs them in a pool of
``jobs`` spawned processes, the longest first (by the last run's times, else typical ones: the longest-
processing-time rule keeps the last worker from starting a long study late). Each worker enables the same
persistent compilation cache; the parent gathers each study's :class:`~h2loop.studies.StudyResult` and the
steps each worker reports, for the live progress line (:class:`ParallelProgress`). Results are the same as in
one process: each study runs alone in its worker, as ``h2loop reproduce NAME`` runs it.
"""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
import pickle
import queue as queue_mod
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

from rich.text import Text

from .progress import Estimates, LiveLine, clock, live_line

__all__ = ["run_parallel", "ParallelProgress"]

_QUEUE = None  # the worker's end of the progress queue (set by _init in each worker process)


def _init(q) -> None:
    global _QUEUE
    _QUEUE = q
    from .cache import enable_compilation_cache

    enable_compilation_cache()


def _study(name: str, out: str, quick: bool):
    """Run study ``name`` in this worker; its typed results are dropped when they cannot be pickled (the
    report, rows and settings the page is built from always can)."""
    import importlib

    from ..studies import STUDIES

    def say(step):
        _QUEUE.put((name, step, time.time()))

    say("starting")
    res = importlib.import_module(STUDIES[name]).reproduce(Path(out), quick=quick, progress=say)
    try:
        pickle.dumps(res.results)
    except Exception:  # noqa: BLE001 - anything unpicklable (a closure in a result): the page does not need it
        res = dataclasses.replace(res, results=None)
    return res


class ParallelProgress(LiveLine):
    """A live line ``elapsed · ≈ remaining · [done/total] study: step | study: step`` for studies running side
    by side; the remaining time is the longer of what the running studies have left and the work still
    queued shared by the workers (from the last run's times, :class:`~h2loop.cli.progress.Estimates`)."""

    def __init__(self, console, names, modes: dict, estimates: Estimates, jobs: int):
        self.names, self.modes, self.est, self.jobs = list(names), dict(modes), estimates, jobs
        self.t_all = time.perf_counter()
        self.running: dict[str, list] = {}  # study -> [start time, step, steps {step: offset}]
        self.done: set[str] = set()
        self.live = live_line(console, self._render)

    def update(self, study: str, step: str, at: float) -> None:
        """A worker reports ``step`` of ``study`` (``at``: its wall-clock time, ``time.time()``)."""
        now = time.perf_counter() - (time.time() - at)
        state = self.running.setdefault(study, [now, step, {}])
        state[1] = step
        state[2].setdefault(step, now - state[0])

    def finish(self, study: str) -> float:
        """``study`` ended: record its times; return its wall time [s]."""
        t0, _, steps = self.running.pop(study, [time.perf_counter(), "", {}])
        wall = time.perf_counter() - t0
        steps.pop("starting", None)
        self.est.record(study, self.modes[study], wall, steps)
        self.done.add(study)
        return wall

    def remaining(self, now: float | None = None) -> float:
        """Estimated seconds until the last study ends."""
        now = time.perf_counter() if now is None else now
        left = [max(self.est.total(s, self.modes[s]) - (now - st[0]), 0.0) for s, st in self.running.items()]
        queued = sum(self.est.total(s, self.modes[s]) for s in self.names
                     if s not in self.done and s not in self.running)
        return max(max(left, default=0.0), (sum(left) + queued) / self.jobs)

    def _render(self):
        now = time.perf_counter()
        active = " | ".join(f"{s} {clock(now - st[0])}: {st[1]}" for s, st in self.running.items())
        return Text.assemble((f"{clock(now - self.t_all)} elapsed", "green"), "  ",
                             (f"≈ {clock(self.remaining(now))} left", "yellow"), "  ",
                             (f"[{len(self.done)}/{len(self.names)} done]", "bold"), f" {active}",
                             no_wrap=True, overflow="ellipsis")


def run_parallel(names, modes: dict, out: Path, jobs: int, estimates: Estimates, console) -> dict:
    """Run ``names`` (each in its mode) in ``jobs`` worker processes; ``{name: StudyResult}`` in the order of
    ``names``. A failing study stops the rest and its error is raised here; so does an interrupt (Ctrl-C): the
    studies still running are terminated, not waited for."""
    order = sorted(names, key=lambda n: -estimates.total(n, modes[n]))
    ctx = mp.get_context("spawn")  # a forked JAX process is not safe to use
    q = ctx.Queue()
    results = {}
    with ParallelProgress(console, names, modes, estimates, jobs) as progress, \
            ProcessPoolExecutor(jobs, mp_context=ctx, initializer=_init, initargs=(q,)) as pool:
        pending = {pool.submit(_study, n, str(out), modes[n]): n for n in order}
        try:
            while pending:
                _drain(q, progress)
                finished, _ = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
                for fut in finished:
                    name = pending.pop(fut)
                    results[name] = fut.result()
                    _drain(q, progress)
                    wall = progress.finish(name)
                    console.print(f"[green]✓[/] {name} in {wall:.1f} s → {out / name}")
        except BaseException:
            _stop(pool, pending)
            raise
    return {n: results[n] for n in names}


def _stop(pool: ProcessPoolExecutor, pending) -> None:
    """Cancel the queued studies and terminate the workers now: leaving the ``with`` block would otherwise wait
    for the studies still running (after Ctrl-C a worker went on for a minute and wrote its study's folder)."""
    for fut in pending:
        fut.cancel()
    for proc in list((getattr(pool, "_processes", None) or {}).values()):  # no public way before Python 3.14
        proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)


def _drain(q, progress: ParallelProgress) -> None:
    while True:
        try:
            study, step, at = q.get_nowait()
        except queue_mod.Empty:
            return
        progress.update(study, step, at)

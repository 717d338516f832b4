"""``run_sweep``: split the remaining designs into chunks, run them on a backend, record each chunk once.

The designs already in ``DIR/results`` are skipped (matched by key), so re-running an interrupted sweep
finishes it without recomputing anything. The folder is held for the run (:mod:`.folder`: one sweep per
folder, one writer at a time), and parts that cannot be used are set aside and their designs recomputed.
Backends: ``local`` (threads over chunks, each chunk one vmapped, jit-compiled simulation; both cores busy)
and ``dask`` (each chunk one task on a dask.distributed cluster).
"""

from __future__ import annotations

import dataclasses
import time

from ..core.errors import H2loopError, ParameterError
from .dataset import scan, set_aside
from .designs import design_key, designs
from .folder import claim

__all__ = ["run_sweep", "SweepReport", "plan_chunks", "MAX_CHUNK_VALUES"]

MAX_CHUNK_VALUES = 2 * 10**9
"""Most logged values in one chunk (``chunk_size`` designs times each design's rows times columns): a chunk's
trajectories are held at once, 8 bytes a value (2e9 values are 16 GB, a large GPU's share)."""


@dataclasses.dataclass(frozen=True)
class SweepReport:
    """What a sweep run did."""

    total: int
    skipped: int
    computed: int
    failed: int
    invalid: int
    wall_s: float
    out_dir: str

    @property
    def designs_per_s(self) -> float:
        """Computed designs per second of wall time."""
        return self.computed / self.wall_s if self.wall_s > 0 else float("nan")


def plan_chunks(spec, out_dir, all_designs=None):
    """All designs, the ones not yet done, and those split into chunks of ``spec.chunk_size``.

    Parts that cannot be used (damaged, or holding designs of another sweep) are set aside first.
    """
    all_designs = designs(spec) if all_designs is None else all_designs
    good, bad = scan(out_dir, {design_key(spec.fingerprint, d) for d in all_designs})
    set_aside(out_dir, bad)
    done = {k for _, keys in good for k in keys}
    todo = [d for d in all_designs if design_key(spec.fingerprint, d) not in done]
    n = spec.chunk_size
    return all_designs, todo, [todo[i:i + n] for i in range(0, len(todo), n)]


def run_sweep(spec, out_dir, *, backend: str = "local", workers: int | None = None,
              scheduler: str | None = None, progress: bool = True, overrides: dict | None = None,
              replace: bool = False) -> SweepReport:
    """Run (or finish) sweep ``spec`` into ``out_dir``; return a :class:`SweepReport`.

    Everything is checked before the first design runs: the backend's options (``workers`` >= 1, a reachable
    ``scheduler``), the output folder (writable, this sweep's or new; ``replace=True`` discards another
    sweep's results there) and the kept trajectory columns.
    """
    if backend not in ("local", "dask"):
        raise ParameterError("backend", backend, "'local' or 'dask'")
    check_workers(workers)
    if backend == "dask" and scheduler:
        from .distributed import check_scheduler

        check_scheduler(scheduler)
    all_designs = designs(spec)
    keys = {design_key(spec.fingerprint, d) for d in all_designs}
    _check_keep(spec, len(all_designs))
    with claim(out_dir, spec, keys, len(all_designs), replace=replace) as out:
        try:
            return _run(spec, out, all_designs, backend, workers, scheduler, progress, overrides)
        except OSError as e:  # a full disk, a folder made read-only meanwhile: the parts written are whole
            raise H2loopError(f"cannot write into {str(out)!r}: {e.strerror or e}; the designs recorded so far "
                              "are kept and a re-run finishes the sweep") from None


MAX_WORKERS = 1024


def check_workers(workers):
    """``workers`` is None or a whole number in [1, :data:`MAX_WORKERS`]."""
    if workers is None:
        return
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= MAX_WORKERS:
        raise ParameterError("--workers", workers, f"a whole number in [1, {MAX_WORKERS}]")


def _check_keep(spec, n_designs: int):
    """A chunk's logged trajectories fit in memory, and the kept trajectory columns exist (checked here when
    the system derives no columns after the run). A sweep whose metrics are computed inside the loop
    (:mod:`.reduced`) logs nothing: its chunks hold a few numbers per design, whatever their size."""
    from ..core.errors import UnknownNameError
    from ..run import prepare
    from ..sim.plan import make_plan
    from .reduced import reduction_plan

    system, scenario = prepare(spec.base)
    plan = make_plan(system.plant, system.controllers, scenario)  # a run too long for one design: refused here
    if reduction_plan(system, scenario, spec.keep) is not None:
        return
    per_design = (plan.n_ticks // plan.log_every + 1) * len(plan.columns)
    if min(spec.chunk_size, n_designs) * per_design > MAX_CHUNK_VALUES:
        raise ParameterError("chunk_size", spec.chunk_size, f"at most {max(1, MAX_CHUNK_VALUES // per_design)} "
                             f"designs here: a chunk holds every design's logged trajectory ({per_design:.3g} "
                             f"values each) and the limit is {MAX_CHUNK_VALUES:.0e} values; or lengthen "
                             "simulation.log_interval")
    if not spec.keep.trajectories or system.postprocess is not None:
        return  # derived columns: checked on the first chunk's trajectories
    for name in spec.keep.trajectories:
        if name not in plan.columns:
            raise UnknownNameError("column in keep.trajectories", name, plan.columns)


def _run(spec, out, all_designs, backend, workers, scheduler, progress, overrides):
    all_designs, todo, chunks = plan_chunks(spec, out, all_designs)
    t0 = time.perf_counter()
    counts = {"ok": 0, "failed": 0, "invalid": 0}
    bar = _Progress(len(all_designs), len(all_designs) - len(todo), enabled=progress)
    with bar:
        if backend == "local":
            from .local import run_local

            results = run_local(spec, out, chunks, workers=workers)
        else:
            from .distributed import run_dask

            results = run_dask(spec, out, chunks, workers=workers, scheduler=scheduler, overrides=overrides)
        for statuses in results:
            for s in statuses:
                counts[s] = counts.get(s, 0) + 1
            bar.advance(len(statuses))
    wall = time.perf_counter() - t0
    return SweepReport(len(all_designs), len(all_designs) - len(todo), sum(counts.values()), counts["failed"],
                       counts["invalid"], wall, str(out))


class _Progress:
    """A rich progress bar with designs/s and time remaining (silent when disabled)."""

    def __init__(self, total, done, enabled=True):
        self.total, self.done, self.enabled = total, done, enabled
        self._p = None

    def __enter__(self):
        if self.enabled:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._p = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                               TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TimeRemainingColumn())
            self._p.__enter__()
            self._task = self._p.add_task("sweep", total=self.total, completed=self.done, rate="")
            self._t0, self._n = time.perf_counter(), 0
        return self

    def advance(self, n):
        if self._p is not None:
            self._n += n
            rate = self._n / max(time.perf_counter() - self._t0, 1e-9)
            self._p.update(self._task, advance=n, rate=f"{rate:.1f} designs/s")

    def __exit__(self, *exc):
        if self._p is not None:
            self._p.__exit__(*exc)

"""``run_sweep``: split the remaining designs into chunks, run them on a backend, record each chunk once.

The designs already in ``DIR/results`` are skipped (matched by key), so re-running an interrupted sweep
finishes it without recomputing anything. Backends: ``local`` (threads over chunks, each chunk one vmapped,
jit-compiled simulation; both cores busy) and ``dask`` (each chunk one task on a dask.distributed cluster).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from ..io.results import write_json
from .dataset import done_keys
from .designs import design_key, designs

__all__ = ["run_sweep", "SweepReport", "plan_chunks"]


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


def plan_chunks(spec, out_dir):
    """All designs, the ones not yet done, and those split into chunks of ``spec.chunk_size``."""
    all_designs = designs(spec)
    done = done_keys(out_dir)
    todo = [d for d in all_designs if design_key(spec.fingerprint, d) not in done]
    n = spec.chunk_size
    return all_designs, todo, [todo[i:i + n] for i in range(0, len(todo), n)]


def run_sweep(spec, out_dir, *, backend: str = "local", workers: int | None = None,
              scheduler: str | None = None, progress: bool = True, overrides: dict | None = None) -> SweepReport:
    """Run (or finish) sweep ``spec`` into ``out_dir``; return a :class:`SweepReport`."""
    out = Path(out_dir)
    all_designs, todo, chunks = plan_chunks(spec, out)
    out.mkdir(parents=True, exist_ok=True)
    write_json({"sweep file": spec.path, "sweep": spec.text, "designs": len(all_designs),
                "varied": list(spec.vary), "chunk size": spec.chunk_size}, out / "sweep.json")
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

"""``h2loop reproduce STUDY|all``: run studies with a live progress line (study, step, elapsed time, an estimate
of what remains: :mod:`h2loop.cli.progress`); several studies run side by side in worker processes
(:mod:`h2loop.cli.parallel`) when ``jobs`` > 1."""

from __future__ import annotations

import time
from pathlib import Path

from ..studies import STUDIES, get_study
from .console import console
from .progress import Estimates, StudyProgress, timings_file

__all__ = ["reproduce", "demo_modes", "default_jobs", "DEMO_REDUCED"]

DEMO_REDUCED = ("hybrid_bicycle", "ethanol_bicycle")
"""Studies the main job (``h2loop demo``) runs in their reduced form: h2loop's own studies, whose full runs (the
hybrid's design sweeps of two routes, the chain's one-hour rides and 500-design buffer sweep) take many minutes
each on a 2-core machine; ``h2loop reproduce NAME`` runs them in full. The seed papers run in full."""


def demo_modes(quick: bool = False) -> dict:
    """``{study: quick}`` of the main job: everything reduced with ``--quick``, else :data:`DEMO_REDUCED` only."""
    return {n: quick or n in DEMO_REDUCED for n in STUDIES}


def default_jobs() -> int:
    """Worker processes of the main job: one per core this process may use."""
    import os

    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def reproduce(study: str, out, quick: bool | dict = False, timings: Path | None | str = "default",
              jobs: int = 1) -> dict:
    """Reproduce ``study`` (or ``"all"``) into ``out``; return each study's :class:`~h2loop.studies.StudyResult`.

    ``quick``: reduced runs, for every study or per study (``{name: quick}``, as :func:`demo_modes`).
    ``timings``: the file of past wall times for the estimate of what remains (default
    :func:`~h2loop.cli.progress.timings_file`; None keeps nothing).
    ``jobs``: worker processes running studies side by side (:func:`~h2loop.cli.parallel.run_parallel`); with
    more than one, a result whose typed ``results`` cannot be pickled comes back with ``results=None`` (its
    rows, report and settings always come back).
    """
    names = list(STUDIES) if study == "all" else [study]
    for n in names:  # unknown names fail before anything runs (a known one is imported where it runs)
        if n not in STUDIES:
            get_study(n)
    modes = {n: bool(quick[n] if isinstance(quick, dict) else quick) for n in names}
    out = Path(out)
    t_all = time.perf_counter()
    estimates = Estimates(timings_file() if timings == "default" else timings)
    if jobs > 1 and len(names) > 1:
        from .parallel import run_parallel

        results = run_parallel(names, modes, out, min(jobs, len(names)), estimates, console)
    else:
        results = _sequential(names, modes, out, estimates)
    if study == "all":
        from ..studies.index import write_index

        index = write_index(out, results, wall=time.perf_counter() - t_all)
        console.print(f"report: {index}")
    console.print(f"done in {time.perf_counter() - t_all:.1f} s")
    return results


def _sequential(names, modes: dict, out: Path, estimates: Estimates) -> dict:
    results = {}
    with StudyProgress(console, names, modes, estimates) as progress:
        for name in names:
            progress.start(name)
            results[name] = get_study(name).reproduce(out, quick=modes[name], progress=progress.update)
            wall = progress.finish()
            console.print(f"[green]✓[/] {name} in {wall:.1f} s → {out / name}")
    return results

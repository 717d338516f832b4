"""``h2loop reproduce STUDY|all``: run studies with a live progress line (study, step, elapsed time, an estimate
of what remains: :mod:`h2loop.cli.progress`)."""

from __future__ import annotations

import time
from pathlib import Path

from ..studies import STUDIES, get_study
from .console import console
from .progress import Estimates, StudyProgress, timings_file

__all__ = ["reproduce", "demo_modes", "DEMO_REDUCED"]

DEMO_REDUCED = ("hybrid_bicycle", "ethanol_bicycle")
"""Studies the main job (``h2loop demo``) runs in their reduced form: h2loop's own studies, whose full runs (the
hybrid's design sweeps of two routes, the chain's one-hour rides and 500-design buffer sweep) take many minutes
each on a 2-core machine; ``h2loop reproduce NAME`` runs them in full. The seed papers run in full."""


def demo_modes(quick: bool = False) -> dict:
    """``{study: quick}`` of the main job: everything reduced with ``--quick``, else :data:`DEMO_REDUCED` only."""
    return {n: quick or n in DEMO_REDUCED for n in STUDIES}


def reproduce(study: str, out, quick: bool | dict = False, timings: Path | None | str = "default") -> dict:
    """Reproduce ``study`` (or ``"all"``) into ``out``; return each study's :class:`~h2loop.studies.StudyResult`.

    ``quick``: reduced runs, for every study or per study (``{name: quick}``, as :func:`demo_modes`).
    ``timings``: the file of past wall times for the estimate of what remains (default
    :func:`~h2loop.cli.progress.timings_file`; None keeps nothing).
    """
    names = list(STUDIES) if study == "all" else [study]
    modules = {n: get_study(n) for n in names}  # unknown names fail before anything runs
    modes = {n: bool(quick[n] if isinstance(quick, dict) else quick) for n in names}
    out = Path(out)
    results = {}
    t_all = time.perf_counter()
    estimates = Estimates(timings_file() if timings == "default" else timings)
    with StudyProgress(console, names, modes, estimates) as progress:
        for name, mod in modules.items():
            progress.start(name)
            results[name] = mod.reproduce(out, quick=modes[name], progress=progress.update)
            wall = progress.finish()
            console.print(f"[green]✓[/] {name} in {wall:.1f} s → {out / name}")
    if study == "all":
        from ..studies.index import write_index

        index = write_index(out, results, wall=time.perf_counter() - t_all)
        console.print(f"report: {index}")
    console.print(f"done in {time.perf_counter() - t_all:.1f} s")
    return results

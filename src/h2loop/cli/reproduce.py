"""``h2loop reproduce STUDY|all``: run studies with a live progress line (study, step, elapsed time, an estimate
of what remains: :mod:`h2loop.cli.progress`)."""

from __future__ import annotations

import time
from pathlib import Path

from ..studies import STUDIES, get_study
from .console import console
from .progress import Estimates, StudyProgress, timings_file

__all__ = ["reproduce"]


def reproduce(study: str, out, quick: bool = False, timings: Path | None | str = "default") -> dict:
    """Reproduce ``study`` (or ``"all"``) into ``out``; return each study's :class:`~h2loop.studies.StudyResult`.

    ``timings``: the file of past wall times for the estimate of what remains (default
    :func:`~h2loop.cli.progress.timings_file`; None keeps nothing).
    """
    names = list(STUDIES) if study == "all" else [study]
    modules = {n: get_study(n) for n in names}  # unknown names fail before anything runs
    out = Path(out)
    results = {}
    t_all = time.perf_counter()
    estimates = Estimates(timings_file() if timings == "default" else timings)
    with StudyProgress(console, names, quick, estimates) as progress:
        for name, mod in modules.items():
            progress.start(name)
            results[name] = mod.reproduce(out, quick=quick, progress=progress.update)
            wall = progress.finish()
            console.print(f"[green]✓[/] {name} in {wall:.1f} s → {out / name}")
    if study == "all":
        from ..studies.index import write_index

        index = write_index(out, results, wall=time.perf_counter() - t_all)
        console.print(f"report: {index}")
    console.print(f"done in {time.perf_counter() - t_all:.1f} s")
    return results

"""``h2loop reproduce STUDY|all``: run studies with a progress display (study, step, elapsed)."""

from __future__ import annotations

import time
from pathlib import Path

from ..studies import STUDIES, get_study
from .console import console

__all__ = ["reproduce"]


def reproduce(study: str, out, quick: bool = False) -> dict:
    """Reproduce ``study`` (or ``"all"``) into ``out``; return each study's summary by name."""
    names = list(STUDIES) if study == "all" else [study]
    modules = {n: get_study(n) for n in names}  # unknown names fail before anything runs
    out = Path(out)
    results = {}
    t_all = time.perf_counter()
    with console.status("starting ...") as status:
        for name, mod in modules.items():
            t0 = time.perf_counter()

            def progress(step, name=name, t0=t0):
                status.update(f"[bold]{name}[/]: {step}  ({time.perf_counter() - t0:.0f} s, "
                              f"total {time.perf_counter() - t_all:.0f} s)")

            progress("starting")
            results[name] = mod.reproduce(out, quick=quick, progress=progress)
            console.print(f"[green]✓[/] {name} in {time.perf_counter() - t0:.1f} s → {out / name}")
    if study == "all":
        from ..studies.index import write_index

        index = write_index(out, results, wall=time.perf_counter() - t_all)
        console.print(f"report: {index}")
    console.print(f"done in {time.perf_counter() - t_all:.1f} s")
    return results

"""Cases of a study that are not one batch: a sweep run by :mod:`h2loop.sweep`, and a computation that runs
simulations of its own (an optimisation).

A :class:`SweepCase` writes its sweep file (and the scenario file the sweep names) into the study's folder, so
that a user can rerun or extend it with ``h2loop sweep``, and runs it with :func:`h2loop.sweep.run_sweep`: one
Parquet dataset per sweep, each design written once. A :class:`Computation` is a named step whose result the
later cases and the analysis read. Both may depend on the cases declared before them: they receive the runs so
far by name.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from pathlib import Path

from ..io.atomic import write_text

__all__ = ["SweepCase", "SweepRun", "Computation", "run_sweep_case", "run_computation"]

Files = Mapping[str, str]


@dataclasses.dataclass(frozen=True)
class SweepCase:
    """A sweep of the study.

    Parameters
    ----------
    name : str
        The case's name (its results folder is ``<study folder>/<folder or name>``).
    files : mapping or callable
        File name → text written into the study's folder (the sweep file and the scenario it names), or a
        function of the runs so far returning them (e.g. a sweep over a tuning an earlier case found).
    spec : str
        Which of the files is the sweep file.
    folder : str
        The results folder's name (default: ``name``).
    section : str
        For the progress line.
    """

    name: str
    files: Files | Callable[[Mapping[str, object]], Files]
    spec: str
    folder: str = ""
    section: str = ""


@dataclasses.dataclass(frozen=True)
class SweepRun:
    """A sweep's outcome: the :class:`h2loop.sweep.SweepReport`, its results folder (read it with
    :func:`h2loop.sweep.read_results`) and its wall time."""

    case: SweepCase
    report: object
    folder: Path
    wall_s: float


@dataclasses.dataclass(frozen=True)
class Computation:
    """A named step that runs simulations of its own: ``run(runs so far, params) -> result``."""

    name: str
    run: Callable[[Mapping[str, object], object], object]
    section: str = ""


def run_sweep_case(case: SweepCase, folder: Path, runs: Mapping[str, object]) -> SweepRun:
    """Write ``case``'s files into ``folder`` and run its sweep into ``folder/<case.folder or name>``."""
    from ..sweep import load_sweep, run_sweep

    files = case.files(runs) if callable(case.files) else case.files
    for name, text in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        write_text(folder / name, text)
    out = folder / (case.folder or case.name)
    t0 = time.perf_counter()
    report = run_sweep(load_sweep(folder / case.spec), out, progress=False, replace=True)
    return SweepRun(case, report, out, time.perf_counter() - t0)


def run_computation(case: Computation, runs: Mapping[str, object], params) -> object:
    """The result of ``case`` given the runs so far."""
    return case.run(runs, params)

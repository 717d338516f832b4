"""The hybrid study: its sweeps and baselines run, the designs gathered into one table, the answer, the
comparison, the report and ``summary.json``."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import pandas as pd

from ...core.errors import H2loopError
from ...core.parameters import ParameterSet
from ...sweep.dataset import load_results
from ..base import Study
from . import comparison, figures, report
from .analysis import CAP, CELLS, M, answer, designs_table, pareto_front
from .cases import EMS, GRIDS, QUICK_EMS, ROUTES, cases

__all__ = ["HybridBicycle", "Results", "RESIDUAL_LIMIT"]

RESIDUAL_LIMIT = 1e-6


@dataclasses.dataclass(frozen=True)
class Results:
    """The study's designs, baselines and answers."""

    params: ParameterSet
    quick: bool
    designs: pd.DataFrame
    """Every design of every sweep, with ``route``, ``ems`` and ``rides`` (:func:`.analysis.designs_table`)."""
    info: Mapping[str, Mapping[str, float]]
    """Per sweep (``"follower R1"``): designs, failed, invalid, wall time."""
    baselines: Mapping[str, Mapping[float, Mapping[str, object]]]
    """Route → stack cells → the stack-only e-bike's numbers (:func:`.cases.baseline`)."""
    answers: tuple[Mapping[str, object], ...]
    """The smallest stack that rides each route with a battery, against stack only (:func:`.analysis.answer`)."""
    residual: float
    """Largest relative residual of the energy closure over every design."""


class HybridBicycle(Study):
    """Fuel cell + battery on the hung2020 routes, four energy managers (parameter set ``hung2020_hybrid``)."""

    name = "hybrid_bicycle"
    title = "Hybrid bicycle: fuel cell + battery, four energy managers on the hung2020 routes"
    causes = comparison.CAUSES

    def parameters(self):
        """The set ``hung2020_hybrid`` (hybrid.md §9: ``hung2020`` + the hybrid keys), named apart from the study."""
        from ... import params as registry

        return registry.load("hung2020_hybrid")

    def cases(self, params):
        return cases(self.quick)

    def analyse(self, runs, params) -> Results:
        sweeps = {(route, ems): runs[f"{ems} {route}"] for route in ROUTES for ems in EMS if f"{ems} {route}" in runs}
        frames = {key: load_results(run.folder).frame for key, run in sweeps.items()}
        info = {f"{ems} {route}": {"designs": run.report.total, "failed": run.report.failed,
                                   "invalid": run.report.invalid, "wall_s": run.wall_s}
                for (route, ems), run in sweeps.items()}
        df = designs_table(frames)
        if (df["status"] != "ok").any():
            bad = df[df["status"] != "ok"].iloc[0]
            raise H2loopError(f"hybrid study: {int((df['status'] != 'ok').sum())} design(s) did not run, e.g. "
                              f"{bad['ems']} {bad['route']} k = {bad[CELLS]:g}: {bad['message']}")
        bases = {route: runs[f"baseline {route}"] for route in ROUTES if f"baseline {route}" in runs}
        answers = tuple(answer(df, bases[r], r) for r in sorted(set(df["route"])))
        residual = float(df[M("energy balance residual [-]")].max())
        return Results(params, self.quick, df, info, bases, answers, residual)

    def values(self, results, params):
        return comparison.values(results, self.published())

    def figures(self, results, folder):
        return figures.write_figures(results.designs, results.baselines, folder)

    def report(self, results, rows, figs):
        return report.build(results, rows, figs, self.quick)

    def summary(self, r) -> dict:
        front = pareto_front(r.designs[r.designs["route"] == "R1"])
        return {"study": self.name, "quick": self.quick, "designs": int(len(r.designs)),
                "energy balance residual [-]": r.residual,
                "energy balance residual within 1e-6": r.residual <= RESIDUAL_LIMIT, "answers": list(r.answers),
                "stack-only baseline": {route: {f"{k:g}": v for k, v in b.items()} for route, b in r.baselines.items()},
                "Pareto front R1": [{"cells": float(row[CELLS]), "energy manager": row["ems"],
                                     "capacity [A h]": float(row[CAP]),
                                     "SOC-corrected hydrogen [g/km]": float(row[M("SOC-corrected hydrogen [g/km]")])}
                                    for _, row in front.iterrows()],
                "sweeps": dict(r.info)}

    def settings(self, params):
        ems = QUICK_EMS if self.quick else EMS
        n = sum(len(g[0]) * len(g[1]) * len(ems) for (q, _), g in GRIDS.items() if q == self.quick)
        return {"parameter set": params.name, "solver": "rk4 (step 1 ms), ticks 10 ms, EMS 0.1 s", "designs": n,
                "quick": self.quick}

"""The Maghfiroh et al. (2020) study: its cases run, measured, compared and reported."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from ...core.parameters import ParameterSet
from ...systems.conveyor import REFERENCE, build
from ..base import Study
from . import comparison, figures, pareto, report
from .cases import KINDS, TESTS, cases, sweep_sizes
from .metrics import LqrDesign, RunMetrics, lqr_design, measure

__all__ = ["Maghfiroh2020", "Results"]


@dataclasses.dataclass(frozen=True)
class Results:
    """The study's runs and what it measured on them."""

    params: ParameterSet
    trajectories: Mapping[str, Mapping[str, object]]
    """Test → controller kind → trajectory."""
    metrics: Mapping[str, Mapping[str, RunMetrics]]
    """Test → controller kind → metrics (Tables 1-3)."""
    lqr: LqrDesign
    """The published LQR gain's design (Section 3)."""
    fronts: Mapping[str, pareto.Front]
    """Controller kind → its designs' energy and ISE on the speed-variation test (beyond the paper)."""


class Maghfiroh2020(Study):
    """Maghfiroh et al. (2020): PID, LQR and hybrid fuzzy-PID speed control of a DC-motor conveyor, the energy
    each uses (parameter set ``maghfiroh2020``)."""

    name = "maghfiroh2020"
    title = "Maghfiroh et al. (2020): energy-saving DC-motor speed control (PID, LQR, fuzzy-PID)"
    causes = comparison.CAUSES

    def cases(self, params):
        return cases(params, self.quick)

    def system(self, params):
        return build(params)

    def analyse(self, runs, params) -> Results:
        trajs = {t: {k: runs[f"{t}/{k}"].trajectory for k in KINDS} for t in TESTS}
        metrics = {t: {k: measure(tr, t) for k, tr in by.items()} for t, by in trajs.items()}
        fronts = {k: pareto.front(runs[f"pareto/{k}"], REFERENCE) for k in ("pid", "lqr", "fuzzy_pid")}
        return Results(params, trajs, metrics, lqr_design(), fronts)

    def values(self, results, params):
        return comparison.values(results)

    def figures(self, results, folder):
        return figures.write_figures(results, folder)

    def report(self, results, rows, figs):
        return report.build(results, rows, figs)

    def summary(self, results) -> dict:
        return {"study": self.name, "quick": self.quick,
                "metrics": {t: {k: m.as_dict() for k, m in by.items()} for t, by in results.metrics.items()},
                "lqr": results.lqr.as_dict(),
                "sweep": {k: {"designs": f.designs, "wall_s": f.wall_s} for k, f in results.fronts.items()}}

    def settings(self, params):
        n_pid, n_lqr, n_fuzzy = sweep_sizes(self.quick)
        n = n_pid ** 2 + n_lqr ** 2 + n_fuzzy ** 3
        return {"parameter set": params.name, "solver": "rk4 (step 0.5 s), controller sample time 0.5 s",
                "Pareto designs": n, "quick": self.quick}

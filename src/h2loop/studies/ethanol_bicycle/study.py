"""The ethanol-chain study: its cases run, the rides and sweeps as typed results, the reference values
compared, the report and ``summary.json``."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from ...core.parameters import ParameterSet
from ..base import Study
from . import comparison, figures, report
from .cases import FULL, QUICK, Setup, cases
from .rides import BicycleRide, Ride, bicycle_ride, chain_ride, tuning_gains
from .summary import summary
from .sweep import minimum_volume, table

__all__ = ["EthanolBicycle", "Results"]

TITLE = "The ethanol-to-wheel chain: reformer, PrOx, buffer, PEM stack and bicycle in one simulation"


@dataclasses.dataclass(frozen=True)
class Results:
    """The study's rides, tunings and sweeps."""

    setup: Setup
    params: ParameterSet
    stair: Ride
    flat: Ride | None
    """The flat ride (full runs only)."""
    bicycle: BicycleRide
    tunings: Mapping[str, list[float]]
    """Tuning name → (K_p1, K_i1, K_p2, K_i2): Table 3, SIMC, optimised."""
    optimisation: Mapping[str, float]
    """The optimiser's record: cost of SIMC, final cost, evaluations, wall time."""
    sweep: Mapping[str, Mapping[str, np.ndarray]]
    """Tuning → the buffer sweep's designs (:func:`.sweep.table`)."""
    minimum: Mapping[str, object]
    """The smallest buffer that never starves the stack (:func:`.sweep.minimum_volume`)."""


class EthanolBicycle(Study):
    """Ethanol → reformer → condenser → PrOx → buffer → PEM stack → bicycle, in one simulation (parameter set
    ``ethanol_bicycle``, docs/models/chain.md)."""

    name = "ethanol_bicycle"
    title = TITLE
    causes = comparison.CAUSES

    @property
    def setup(self) -> Setup:
        return QUICK if self.quick else FULL

    def cases(self, params):
        return cases(self.setup, params)

    def analyse(self, runs, params) -> Results:
        opt = runs["optimised"]
        tunings = tuning_gains(params) | {"optimised": opt["gains"]}
        sweep = {name: table(runs[f"sweep {name}"]) for name in tunings}
        return Results(self.setup, params, chain_ride(runs["stair"], params),
                       chain_ride(runs["flat"], params) if "flat" in runs else None, bicycle_ride(runs["bicycle"]),
                       tunings, {k: v for k, v in opt.items() if k != "gains"}, sweep, minimum_volume(sweep))

    def values(self, results, params):
        return comparison.values(results)

    def figures(self, results, folder):
        return figures.write_figures(results, folder)

    def report(self, results, rows, figs):
        return report.build(self, results, self.summary(results), rows, figs)

    def summary(self, results) -> dict:
        return summary(results, self.quick)

    def settings(self, params):
        return {"parameter set": params.name, "solver": "cosim (1 s tick, reformer 50 ms, bicycle 1 ms, "
                "buffer 0.1 s)", "duration [s]": self.setup.duration, "mode": "quick" if self.quick else "full"}

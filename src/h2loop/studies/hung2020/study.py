"""The Hung & Lim (2020) study: its cases run, measured as the specification says, compared and reported.

Metrics follow the specification (docs/studies/hung2020.md): stack power, flows and speeds are window means
of the logged samples, forces and speeds ``max`` over the run, distances final values.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from ...core.parameters import ParameterSet
from ...systems import bicycle as bike
from ..base import Study
from . import comparison, figures, report
from .cases import FULL, QUICK, Setup, cases

__all__ = ["Hung2020", "Results", "Family"]


@dataclasses.dataclass(frozen=True)
class Family:
    """One case's runs: the trajectory with every output (a leading design axis), the designs' labels and the
    specification's metrics (:func:`h2loop.systems.bicycle.metrics`: label → one value per design)."""

    name: str
    trajectory: object
    labels: tuple[str, ...]
    metrics: Mapping[str, np.ndarray]


@dataclasses.dataclass(frozen=True)
class Results:
    """The study's runs by section of the paper, and the setup they ran with."""

    setup: Setup
    params: ParameterSet
    """The parameter set the cases ran with (``hung2020``)."""
    rider: Family
    """Section 3.1, Fig. 3: human power only, rider masses."""
    cells: Family
    """Section 3.2, Figs. 4-6: number of cells."""
    pressure: Family
    """Section 3.3, Figs. 7-9: hydrogen pressure."""
    slope: Family
    """Section 3.4, Fig. 10: the grade staircase without and with PI speed control."""

    def contrast(self) -> dict:
        """h2loop's values the physical-consistency findings set beside the paper's."""
        s, cells, pres = self.setup, self.cells.metrics, self.pressure.metrics
        fuel = [float(self.slope.metrics[f"mean hydrogen flow {w} [lpm]"][1]) for w in comparison.STAGES]
        k_power = {k: float(v) for k, v in zip(s.cells, cells["mean stack power sweep [W]"], strict=True)}
        i10, i35 = s.pressures.index(1.0), s.pressures.index(3.5)

        def gain(key):
            return 100 * (float(pres[key][i35]) / float(pres[key][i10]) - 1)

        return {"pi_fuel_lpm": fuel, "k_power": k_power,
                "force_max": float(cells["max propulsion force [N]"][s.cells.index(40.0)]),
                "pressure_gain": (gain("mean stack power sweep [W]"), gain("max speed [m/s]"),
                                  gain("final distance [m]"))}


class Hung2020(Study):
    """Hung & Lim (2020), Energies 13, 2986: the fuel-cell pedal-assist bicycle (parameter set ``hung2020``)."""

    name = "hung2020"
    title = "Hung & Lim (2020): fuel-cell pedal-assist bicycle"
    causes = comparison.CAUSES

    @property
    def setup(self) -> Setup:
        return QUICK if self.quick else FULL

    def cases(self, params):
        return cases(self.setup, params)

    def system(self, params):
        return bike.build(params)

    def analyse(self, runs, params) -> Results:
        fams = {}
        for name, run in runs.items():
            # the engine logs states and V_s only; the other outputs from the logged samples
            traj = bike.with_outputs(run.trajectory, run.system.plant, run.plant_params)
            m = bike.metrics(traj.columns, self.setup.windows, self.setup.flat_max_window)
            fams[name] = Family(name, traj, run.labels, m)
        return Results(self.setup, params, **fams)

    def values(self, results, params):
        return comparison.values(results, params)

    def figures(self, results, folder):
        return figures.write_figures(results, results.params, folder)

    def report(self, results, rows, figs):
        published = {p.key: p.value for p in self.published()}
        return report.build(self, results, rows, figs, published)

    def settings(self, params):
        return {"parameter set": params.name, "solver": "rk4, h = 1 ms, T_s = 10 ms",
                "duration [s]": self.setup.duration, "mode": "quick" if self.quick else "full"}

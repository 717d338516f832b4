"""The runs of Hung & Lim (2020), by section of the paper: each family one case, its designs one batch.

- Section 3.1, Fig. 3: human power only (motor unpowered, d ≡ 0), rider mass 55-95 kg with
  F_h = 125 N · M_r / 75 kg;
- Section 3.2, Figs. 4-6: k = 10, 20, 30, 40 cells at 1.5 bar, flat road, no speed control;
- Section 3.3, Figs. 7-9: hydrogen pressure 1.0-3.5 bar at k = 40;
- Section 3.4, Fig. 10: the grade staircase 0 → 1.7 % (40 s) → 2.6 % (80 s), without and with PI speed control.
"""

from __future__ import annotations

import dataclasses

from ...core.scenario import Scenario, SolverOptions
from ...core.signal import Constant
from ...systems import bicycle as bike
from ..case import Case

__all__ = ["Setup", "FULL", "QUICK", "RK4", "cases"]

RK4 = SolverOptions("rk4", 1e-3)


@dataclasses.dataclass(frozen=True)
class Setup:
    """Durations and designs of one reproduction (the full paper, or the reduced test version)."""

    duration: float
    stages: tuple[float, float]
    cells: tuple[float, ...]
    pressures: tuple[float, ...]
    masses: tuple[float, ...]

    @property
    def windows(self) -> dict:
        """The spec's windows, scaled to the stages: last 5 s of each stage, last 10 s for the sweep."""
        (t1, t2), T = self.stages, self.duration
        return {"flat": (t1 - 5, t1), "grade 1.7 %": (t2 - 5, t2), "grade 2.6 %": (T - 5, T),
                "sweep": (T - 10, T)}

    @property
    def flat_max_window(self) -> tuple[float, float]:
        """The last 10 s of the flat stage ([30, 40) s in the paper's run)."""
        return (self.stages[0] - 10, self.stages[0])


FULL = Setup(120.0, (40.0, 80.0), (10.0, 20.0, 30.0, 40.0), (1.0, 1.5, 2.0, 2.5, 3.0, 3.5),
             (55.0, 65.0, 75.0, 85.0, 95.0))
QUICK = Setup(20.0, (8.0, 14.0), (10.0, 40.0), (1.0, 3.5), (55.0, 95.0))


def cases(setup: Setup, ps) -> tuple[Case, ...]:
    """The four families of runs of ``setup`` with parameter set ``ps`` (``hung2020``)."""
    T = setup.duration
    flat = Scenario(T, {"grade": Constant(0.0)}, solver=RK4)
    t1, t2 = setup.stages
    slope = Scenario(T, {"grade": bike.slope_staircase((0.0, t1, t2))}, solver=RK4)
    human = Scenario(T, {"grade": Constant(0.0), "converter ratio": Constant(0.0)}, solver=RK4,
                     tick=ps["controller.sample_time"])
    m0, f0 = ps["plant.rider.mass"], ps["plant.rider.pedal_force"]
    return (
        Case("rider", human, tuple({"plant.rider.mass": m, "plant.rider.pedal_force": f0 * m / m0}
                                   for m in setup.masses),
             tuple(f"M_r = {m:g} kg" for m in setup.masses), controlled=False,
             section="Fig. 3: human power only, rider masses"),
        Case("cells", flat, tuple({"plant.stack.cells": k} for k in setup.cells),
             tuple(f"k = {k:g}" for k in setup.cells), section="Figs. 4-6: number of cells"),
        Case("pressure", flat, tuple({"plant.stack.fuel_pressure": p} for p in setup.pressures),
             tuple(f"P_H2 = {p:g} bar" for p in setup.pressures), section="Figs. 7-9: hydrogen pressure"),
        Case("slope", slope, ({"controller.speed_control": False}, {"controller.speed_control": True}),
             ("without control", "with PI control"), section="Fig. 10: slope without and with control"),
    )

"""``PlantTicks``: a plant's own co-simulation scheme over each communication tick (scenario name ``"cosim"``)."""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import equinox as eqx

from ...core.errors import ParameterError
from ...core.solver import AbstractSolver

__all__ = ["PlantTicks"]


class PlantTicks(AbstractSolver):
    """Advance a plant that brings its own tick scheme (``plant.tick_advance``), e.g. the ethanol chain, whose
    components each step at their own rate between the supervisor's ticks and sample the scenario's signals
    (the road grade) at their own rates.

    The engine hands the scenario's signals to the solver before the loop (:meth:`with_signals`); the plant's
    ``tick_advance(signals, batched)`` returns ``advance(t0, dt, x, u, p) -> (x1, status)``. Carries no state.

    Parameters
    ----------
    signals : mapping or None
        The scenario's signals (set by the engine).
    vectorised : bool
        The form traced for a batch of designs (no packed invariants; :meth:`batched`).
    """

    signals: object = None
    vectorised: bool = eqx.field(static=True, default=False)
    name: ClassVar[str] = "cosim"

    def check(self, plant) -> None:
        if not plant.own_ticks:
            raise ParameterError("simulation.solver", "cosim",
                                 f"a plant with its own tick scheme (own_ticks, tick_advance); "
                                 f"{type(plant).__name__} has none")

    def with_signals(self, signals) -> PlantTicks:
        return dataclasses.replace(self, signals=dict(signals))

    def init(self, plant, t0, x0, u, p):
        return ()

    def advance(self, plant, t0, dt, x, u, p, state):
        x1, status = plant.tick_advance(self.signals, self.vectorised)(t0, dt, x, u, p)
        return x1, state, status

    def batched(self) -> PlantTicks:
        return dataclasses.replace(self, vectorised=True)

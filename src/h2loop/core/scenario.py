"""What to simulate: duration, schedules, initial state, solver and logging.

A :class:`Scenario` is independent of any plant: the same scenario runs any plant whose inputs it (or a
controller) supplies, as an experiment in PyBaMM runs any model.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

from .errors import ParameterError
from .signal import AbstractSignal, Constant

__all__ = ["Scenario", "SolverOptions", "SOLVERS"]

SOLVERS = ("rk4", "tsit5", "dopri5", "kvaerno5", "rosenbrock", "cosim")
"""Solver names: fixed-step classical Runge-Kutta; adaptive explicit; adaptive implicit (stiff); adaptive
linearly implicit ROS3 with block substitution for block lower-triangular Jacobians (stiff, structured); the
plant's own co-simulation tick scheme (a plant with ``tick_advance``, e.g. the ethanol chain, whose components
advance each with their own steps between ticks)."""


@dataclasses.dataclass(frozen=True)
class SolverOptions:
    """How the plant is integrated between ticks.

    Parameters
    ----------
    method : str
        One of :data:`SOLVERS`.
    step : float
        Fixed step of ``"rk4"`` [s]; rounded down so that a whole number of steps fits one tick.
    rtol, atol : float
        Tolerances of the adaptive methods.
    max_steps : int
        Most steps an adaptive method may take within one tick before it reports failure.
    groups : tuple of (tuple of str, SolverOptions)
        Multirate co-simulation of a composite plant: each group of components (by name) advanced by its own
        solver between ticks, the other groups' states held (:mod:`h2loop.sim.multirate`); the components in
        no group are advanced together by this solver. Empty: the whole plant with this solver.
    """

    method: str = "rk4"
    step: float = 1e-3
    rtol: float = 1e-8
    atol: float = 1e-10
    max_steps: int = 4096
    groups: tuple = ()

    def __post_init__(self):
        groups = tuple((tuple(names), o) for names, o in self.groups)
        for names, o in groups:
            if not names or not all(isinstance(n, str) for n in names):
                raise ParameterError("simulation.groups.components", list(names), "a non-empty list of names")
            if not isinstance(o, SolverOptions) or o.groups:
                raise ParameterError("simulation.groups", o, "SolverOptions without groups of their own")
        object.__setattr__(self, "groups", groups)
        if self.method not in SOLVERS:
            raise ParameterError("simulation.solver", self.method, "one of " + ", ".join(SOLVERS))
        for name, v, lo, hi in (("step", self.step, 0.0, 1e4), ("rtol", self.rtol, 0.0, 1.0),
                                ("atol", self.atol, 0.0, 1.0)):
            if not (lo < v <= hi):
                raise ParameterError(f"simulation.{name}", v, f"({lo:g}, {hi:g}]")
        if not (isinstance(self.max_steps, int) and self.max_steps >= 1):
            raise ParameterError("simulation.max_steps", self.max_steps, "an integer >= 1")


@dataclasses.dataclass(frozen=True)
class Scenario:
    """An experiment.

    Parameters
    ----------
    duration : float
        Simulated time [s]; the run covers ``[0, duration]``.
    signals : mapping of str to AbstractSignal or float
        Schedules by name. A plant input with the same name, not written by a controller, is driven by it.
    initial_state : mapping of str to float
        States to start from, by name; the others start at the plant's ``initial_state``.
    solver : SolverOptions
        Integration method and tolerances.
    log_interval : float or None
        Interval of the logged samples [s]; a whole multiple of the base tick. ``None``: every tick.
    tick : float or None
        Base tick when no controller sets one [s]. Default: ``log_interval`` or ``duration / 1000``.
    units : mapping of str to str
        Declared units of signals by name; a signal without one takes the unit of what it feeds
        (:mod:`h2loop.core.signal_units`), and a declared unit must equal that.
    """

    duration: float
    signals: Mapping[str, AbstractSignal] = dataclasses.field(default_factory=dict)
    initial_state: Mapping[str, float] = dataclasses.field(default_factory=dict)
    solver: SolverOptions = dataclasses.field(default_factory=SolverOptions)
    log_interval: float | None = None
    tick: float | None = None
    units: Mapping[str, str] = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        if not (isinstance(self.duration, int | float) and 0 < self.duration <= 1e9):
            raise ParameterError("simulation.duration", self.duration, "(0, 1e9] s")
        sig = {k: (v if isinstance(v, AbstractSignal) else Constant(float(v))) for k, v in self.signals.items()}
        object.__setattr__(self, "signals", sig)
        for name, v in (("log_interval", self.log_interval), ("tick", self.tick)):
            if v is not None and not (0 < v <= self.duration):
                raise ParameterError(f"simulation.{name}", v, f"(0, {self.duration:g}] s (the duration)")

    def base_tick(self, sample_times) -> float:
        """The engine's tick: the fastest controller's sample time, else ``tick``, else ``log_interval``."""
        if sample_times:
            return min(sample_times)
        if self.tick is not None:
            return self.tick
        return self.log_interval if self.log_interval is not None else self.duration / 1000.0


def ratio(a: float, b: float, name: str, value: float, what: str) -> int:
    """``a / b`` as an integer, or a :class:`ParameterError` naming ``name`` when it is not whole."""
    r = a / b
    n = round(r)
    if n < 1 or not math.isclose(r, n, rel_tol=1e-9, abs_tol=1e-9):
        raise ParameterError(name, value, f"a whole multiple of {what}")
    return int(n)

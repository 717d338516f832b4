"""What to simulate: duration, schedules, initial state, solver and logging.

A :class:`Scenario` is independent of any plant: the same scenario runs any plant whose inputs it (or a
controller) supplies, as an experiment in PyBaMM runs any model.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping

from .errors import ParameterError
from .signal import AbstractSignal, Constant
from .solver import AbstractSolver

__all__ = ["Scenario", "SolverOptions", "SOLVERS", "Bound", "BOUNDS", "check_bound"]

SOLVERS = ("rk4", "tsit5", "dopri5", "kvaerno5", "rosenbrock", "ros34pw2", "cosim")
"""Solver names of scenario files: fixed-step classical Runge-Kutta; adaptive explicit; adaptive implicit (stiff);
adaptive linearly implicit ROS3 with block substitution for block lower-triangular Jacobians (stiff, structured);
the Rosenbrock-W ROS34PW2, which keeps its Jacobian over many steps; the plant's own co-simulation tick scheme
(a plant with ``own_ticks`` and ``tick_advance``, e.g. the ethanol chain, whose components advance each with
their own steps between ticks). Each names a solver class of :mod:`h2loop.sim.solvers` (``RK4``, ``Tsit5``, ``Dopri5``,
``Kvaerno5``, ``ROS3``, ``ROS34PW2``, ``PlantTicks``)."""


@dataclasses.dataclass(frozen=True)
class Bound:
    """The valid range of a scenario number: ``lo < v`` (``lo <= v`` when ``lo_closed``) and ``v <= hi``."""

    lo: float
    hi: float
    unit: str = ""
    lo_closed: bool = False
    integer: bool = False

    def contains(self, v) -> bool:
        if isinstance(v, bool) or not isinstance(v, numbers.Integral if self.integer else numbers.Real):
            return False
        return (self.lo <= v if self.lo_closed else self.lo < v) and v <= self.hi

    def text(self) -> str:
        kind = "an integer " if self.integer else ""
        unit = f" {self.unit}" if self.unit else ""
        return f"{kind}{'>=' if self.lo_closed else '>'} {self.lo:g} and <= {self.hi:g}{unit}"


BOUNDS = {
    "duration": Bound(0.0, 1e9, "s"),
    "step": Bound(0.0, 1e4, "s"),
    "rtol": Bound(0.0, 1.0),
    "atol": Bound(0.0, 1.0),
    "max_steps": Bound(1, 10_000_000, lo_closed=True, integer=True),
}
"""The ranges of the ``[simulation]`` numbers (and of each ``[[simulation.groups]]``'s solver): the one place
they are written; :class:`SolverOptions`, :class:`Scenario` and the solver objects check them, scenario files
through them. ``log_interval`` and ``tick`` lie in ``(0, duration]``."""


def check_bound(key: str, value, name: str | None = None) -> None:
    """Raise a :class:`ParameterError` naming ``name`` (default ``simulation.<key>``) when ``value`` is outside
    ``BOUNDS[key]``."""
    bound = BOUNDS[key]
    if not bound.contains(value):
        raise ParameterError(name or f"simulation.{key}", value, bound.text())


@dataclasses.dataclass(frozen=True)
class SolverOptions:
    """How the plant is integrated between ticks, by name, as scenario files say it.

    The engine builds the solver object it names (:func:`h2loop.sim.solvers.from_options`); a scenario may
    also take a solver object directly.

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
        solver between ticks, the other groups' states held (:class:`h2loop.sim.solvers.Multirate`); the
        components in no group are advanced together by this solver. Empty: the whole plant with this solver.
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
        for key in ("step", "rtol", "atol", "max_steps"):
            check_bound(key, getattr(self, key))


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
    solver : SolverOptions or AbstractSolver
        Integration method and tolerances: options naming a solver, or a solver object
        (e.g. ``h2loop.sim.solvers.ROS3(rtol=1e-6)``).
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
    solver: SolverOptions | AbstractSolver = dataclasses.field(default_factory=SolverOptions)
    log_interval: float | None = None
    tick: float | None = None
    units: Mapping[str, str] = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        check_bound("duration", self.duration)
        if not isinstance(self.solver, SolverOptions | AbstractSolver):
            raise ParameterError("solver", type(self.solver).__name__, "a SolverOptions or an AbstractSolver")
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

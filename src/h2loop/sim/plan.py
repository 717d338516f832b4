"""The static plan of a run: base tick, tick counts, logging, signal routing and column labels.

Everything here is decided in Python before tracing, validated with errors that name the scenario key.
"""

from __future__ import annotations

import dataclasses
import math

from ..core.errors import H2loopError, ParameterError, UnknownNameError
from ..core.scenario import Scenario, ratio
from ..core.signal_units import signal_label, signal_units
from ..core.solver import AbstractSolver
from .reductions import Reductions
from .solvers import RK4, from_options

__all__ = ["Plan", "make_plan", "MAX_TICKS", "MAX_VALUES"]

MAX_TICKS = 10**9
"""Most base ticks in one run (``duration / tick``): beyond, a run takes hours and a tick counter nears 2**31."""
MAX_VALUES = 10**8
"""Most logged values in one run (rows ``duration / log_interval + 1`` times columns): the trajectory is held in
memory, 8 bytes a value (10**8 values are 800 MB)."""


@dataclasses.dataclass(frozen=True)
class Plan:
    """Hashable description of the loop structure (a static argument of the jit-compiled engine)."""

    tick: float
    n_ticks: int
    log_every: int
    multiples: tuple[int, ...]
    signal_names: tuple[str, ...]
    input_names: tuple[str, ...]
    solver: AbstractSolver
    columns: tuple[str, ...]
    extra_keys: tuple[str, ...]
    initial: tuple[tuple[int, float], ...]
    batched: bool = False
    """Traced for a batch of designs (``vmap``): the right-hand side's invariants are left to XLA's hoisting
    (over a batch they are contiguous vectors) instead of packed (:mod:`.hoist`), and ``log``/``cos`` of
    :mod:`h2loop.core.fastmath` take their vectorisable form."""
    reductions: Reductions | None = None
    """Running reductions computed in the loop instead of logged rows (:mod:`.reductions`)."""
    logged: tuple[int, ...] | None = None
    """Indices in ``columns`` of the columns logged, in this order (None: every column); a run that needs a
    few columns (a fit's residuals) evaluates and keeps only those (:attr:`width` of them)."""
    lanes: int = 1
    """Lanes each tick is traced in by a ``vmap`` outside the engine (designs, starts, forward-mode tangent
    directions): the loop's small buffers (blocks of logged rows, the packed invariants) are sized for them."""
    checkpoint: bool = False
    """Wrap each tick in ``jax.checkpoint``: reverse mode through the loop then stores the carry of each tick
    and recomputes the tick's RK4 stages in the backward pass instead of storing them (no effect on values)."""

    @property
    def width(self) -> int:
        """Number of logged columns."""
        return len(self.columns) if self.logged is None else len(self.logged)

    @property
    def logged_columns(self) -> tuple[str, ...]:
        """Labels of the logged columns, in the order of a logged row."""
        return self.columns if self.logged is None else tuple(self.columns[i] for i in self.logged)

    @property
    def method(self) -> str:
        """The solver's name."""
        return self.solver.name

    @property
    def steps_per_tick(self) -> int | None:
        """Fixed steps per tick (RK4), else ``None``."""
        return self.solver.steps(self.tick) if isinstance(self.solver, RK4) else None


def make_plan(plant, controllers, scenario: Scenario) -> Plan:
    """Check that the plant, controllers and scenario fit together and fix the loop structure."""
    tick, multiples, n_ticks, log_every = _ticks(controllers, scenario)
    written = {v.name for c in controllers for v in c.outputs}
    signal_names = tuple(scenario.signals)
    input_names = tuple(v.name for v in plant.inputs)
    for name in input_names:
        if name not in written and name not in scenario.signals:
            raise H2loopError(
                f"plant input {name!r} of {type(plant).__name__} is written by no controller and given by no "
                f"signal: add a signal named {name!r} to the scenario (signals.{name})")
    initial = _initial(plant, scenario)
    solver = from_options(scenario.solver)
    solver.check(plant)
    cols, extra_keys = _columns(plant, controllers, scenario, input_names, written)
    _check_size(n_ticks, log_every, tick, scenario, len(cols))
    return Plan(tick, n_ticks, log_every, multiples, signal_names, input_names, solver, tuple(cols),
                tuple(extra_keys), tuple(initial))


def _ticks(controllers, scenario):
    """``(tick, multiples, n_ticks, log_every)``: the base tick, each controller's period in ticks, the ticks
    of the run and the ticks between logged rows."""
    times = [float(c.sample_time) for c in controllers]
    for c, ts in zip(controllers, times, strict=True):
        if not (ts > 0 and math.isfinite(ts)):
            raise ParameterError(f"{type(c).__name__}.sample_time", ts, "(0, inf) s")
    tick = scenario.base_tick(times)
    multiples = tuple(ratio(ts, tick, f"{type(c).__name__}.sample_time", ts, f"the base tick {tick:g} s")
                      for c, ts in zip(controllers, times, strict=True))
    n_ticks = ratio(scenario.duration, tick, "simulation.duration", scenario.duration,
                    f"the base tick {tick:g} s")
    log_every = 1
    if scenario.log_interval is not None:
        log_every = ratio(scenario.log_interval, tick, "simulation.log_interval", scenario.log_interval,
                          f"the base tick {tick:g} s")
        if n_ticks % log_every:
            raise ParameterError("simulation.log_interval", scenario.log_interval,
                                 f"a divisor of the duration {scenario.duration:g} s")
    return tick, multiples, n_ticks, log_every


def _initial(plant, scenario) -> list[tuple[int, float]]:
    """``(state index, value)`` of each initial value the scenario sets (by state name or label)."""
    known_states = {v.name: i for i, v in enumerate(plant.states)} | {
        v.label: i for i, v in enumerate(plant.states)}
    initial = []
    for name, value in scenario.initial_state.items():
        if name not in known_states:
            raise UnknownNameError(f"state of {type(plant).__name__} (initial.{name})", name,
                                   [v.name for v in plant.states])
        if not math.isfinite(float(value)):
            raise ParameterError(f"initial.{name}", value, "a finite number")
        initial.append((known_states[name], float(value)))
    return initial


def _columns(plant, controllers, scenario, input_names, written):
    """The logged column labels and the bus keys of the extra ones (controller outputs that feed no plant
    input, then signals that are neither plant inputs nor controller outputs)."""
    cols = ["time [s]"] + [v.label for v in plant.states] + [v.label for v in plant.inputs]
    cols += [v.label for v in plant.outputs]
    seen = set(cols)
    extra_keys = []
    for c in controllers:
        for v in c.outputs:
            if v.name not in input_names and v.label not in seen:
                cols.append(v.label)
                extra_keys.append(v.name)
                seen.add(v.label)
    signal_names = tuple(scenario.signals)
    units = signal_units(plant, controllers, signal_names, scenario.units)
    for name in signal_names:
        if name not in input_names and name not in written:
            label = signal_label(name, units[name])
            if label not in seen:
                cols.append(label)
                extra_keys.append(name)
                seen.add(label)
    if len(set(cols)) != len(cols):
        dup = sorted({c for c in cols if cols.count(c) > 1})
        raise H2loopError(f"{type(plant).__name__}: duplicate signal labels {dup}")
    return cols, extra_keys


def _check_size(n_ticks, log_every, tick, scenario, n_columns):
    """Refuse, before anything is allocated, a run whose ticks or logged values exceed the limits."""
    if n_ticks > MAX_TICKS:
        raise ParameterError("simulation.duration", scenario.duration,
                             f"at most {MAX_TICKS:.0e} base ticks of {tick:g} s (this run has {n_ticks:.3e}): "
                             "shorten the duration or lengthen the sample times")
    rows = n_ticks // log_every + 1
    if rows * n_columns > MAX_VALUES:
        given = scenario.log_interval if scenario.log_interval is not None else f"unset (every tick, {tick:g} s)"
        raise ParameterError("simulation.log_interval", given,
                             f"a logged trajectory of at most {MAX_VALUES:.0e} values (this run logs {rows:.3e} "
                             f"rows of {n_columns} columns, every {log_every * tick:g} s of {scenario.duration:g} "
                             "s): lengthen log_interval or shorten the duration")

"""A validated scenario file → its system and scenario (:func:`prepare`) → one simulation (:func:`run_spec`)."""

from __future__ import annotations

import dataclasses
import time

from .. import __version__
from ..core.scenario import Scenario
from ..io.scenario_file import ScenarioSpec
from ..sim import simulate

__all__ = ["run_spec", "prepare"]


def prepare(spec: ScenarioSpec, params=None):
    """The system of ``spec`` (or of ``params``, a variant of its set) and the scenario with its signals."""
    from ..systems import build

    system = build(spec.params if params is None else params, spec.distance_signals)
    signals = dict(system.signals) | dict(spec.signals)
    initial = dict(system.initial_state) | dict(spec.scenario.initial_state)
    scenario = dataclasses.replace(spec.scenario, signals=signals, initial_state=initial)
    _check_signals(system, scenario, spec.signals)
    return system, scenario


def run_spec(spec: ScenarioSpec):
    """Simulate a validated scenario; return ``(system, trajectory, summary)``."""
    system, scenario = prepare(spec)
    t0 = time.perf_counter()
    traj = simulate(system.plant, system.controllers, scenario)
    wall = time.perf_counter() - t0
    if system.postprocess is not None:
        traj = system.postprocess(traj)
    summary = {
        "h2loop": __version__,
        "parameter set": spec.params.name,
        "system": spec.params.system,
        "description": spec.description,
        "solver": scenario.solver.method,
        "duration [s]": scenario.duration,
        "wall time [s]": wall,
        "final": traj.final(),
        "metrics": system.summarize(traj) if system.summarize is not None else {},
        "overrides": {k: p.value for k, p in spec.params.parameters.items() if p.tag == "user"},
    }
    return system, traj, summary


_BY_DISTANCE = {"grade": 'give it by distance, kind = "route" or "distance_steps"',
                "wind speed": 'give it by distance, kind = "distance_steps", or in the route file\'s wind [m/s] column'}


def _check_signals(system, scenario: Scenario, given=()):
    """Every signal is one of the system's or a plant input, and in the unit of what it feeds; none of the
    scenario's own (``given``) is an input a controller writes (the route's grade and wind on the hybrid
    bicycle), which would be overwritten."""
    from ..core.errors import ScenarioError, UnknownNameError
    from ..core.signal_units import signal_units

    written = {v.name for c in system.controllers for v in c.outputs} & {v.name for v in system.plant.inputs}
    for name in given:
        if name in written:
            hint = f" ({_BY_DISTANCE[name]})" if name in _BY_DISTANCE else ""
            raise ScenarioError(f"signals.{name}: input {name!r} of this system is written by its controllers, not "
                                f"by a signal of time{hint}")

    inputs = {v.name for v in system.plant.inputs}
    known = set(system.signals) | inputs
    for name in scenario.signals:
        if name not in known:
            raise UnknownNameError(f"signal of system {type(system.plant).__name__} (signals.{name})", name,
                                   known)
    signal_units(system.plant, system.controllers, scenario.signals, scenario.units)

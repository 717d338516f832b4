"""A study's cases: named families of runs, each one scenario and its designs, run through the library.

A :class:`Case` is what PyBaMM's ``BatchStudy`` calls one experiment with its permutations: a
:class:`~h2loop.core.scenario.Scenario` (or a scenario file) and the designs to run it with, each design a set
of parameter-set overrides (``{"plant.stack.cells": 30}``). :func:`run_case` runs every design of a case as one
vmapped :func:`h2loop.sim.batch` (a case without designs is one :func:`h2loop.sim.simulate`) and returns a
:class:`CaseRun`, the typed result the study measures.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from pathlib import Path

from ..core.errors import H2loopError
from ..core.parameters import ParameterSet
from ..core.scenario import Scenario
from ..core.trajectory import Trajectory
from ..systems.base import System

__all__ = ["Case", "CaseRun", "run_case"]


@dataclasses.dataclass(frozen=True)
class Case:
    """One family of runs of a study.

    Parameters
    ----------
    name : str
        The case's name; a published number names the case it compares with.
    scenario : Scenario or path
        The schedules, duration and solver; a path is a scenario file (:func:`h2loop.io.load_scenario`), whose
        parameter overrides apply to every design and whose duration ``duration`` may replace.
    designs : tuple of mapping
        Parameter-set overrides, one mapping per design (``{"plant.stack.cells": 30.0}``), applied through the
        system's binding without rebuilding it; empty: one run with the parameter set as it is.
    overrides : mapping
        Parameter-set overrides of the whole case, structural ones included (``{"controller.type": "lqr"}``):
        the system is built from the overridden set (once for all cases with the same overrides).
    parameter_set : str
        Another registered parameter set the case runs with instead of the study's (the overrides apply to it).
    warm : bool
        Run twice and keep the second run, so that its wall and CPU time leave compilation out.
    controller_params : pytree, optional
        Designs that are not parameter-set keys (e.g. gains computed from LQR weights): the first controller's
        parameters with a leading design axis (:func:`h2loop.sim.stack`); give ``labels`` or none.
    labels : tuple of str
        One label per design, for figures and tables (default: the overrides written out).
    controlled : bool
        False runs the plant alone (its inputs from the scenario's signals), True with the system's controllers.
    duration : float, optional
        Replaces the scenario file's duration (e.g. a reduced run).
    section : str
        Where in the paper the case comes from ("Section 3.2, Figs. 4-6"), for the progress line and reports.
    segment : int, optional
        Ticks per compiled segment of a case without designs (``simulate(..., segment=)``): runs of every length
        share one compiled loop.
    """

    name: str
    scenario: Scenario | str | Path
    designs: tuple[Mapping[str, object], ...] = ()
    labels: tuple[str, ...] = ()
    overrides: Mapping[str, object] = dataclasses.field(default_factory=dict)
    controller_params: object = None
    parameter_set: str = ""
    warm: bool = False
    controlled: bool = True
    duration: float | None = None
    section: str = ""
    segment: int | None = None

    def __post_init__(self):
        if self.designs and self.controller_params is not None:
            raise H2loopError(f"case {self.name!r}: give designs or controller_params, not both")
        if self.labels and self.designs and len(self.labels) != len(self.designs):
            raise H2loopError(f"case {self.name!r}: {len(self.labels)} labels for {len(self.designs)} designs "
                              "(give one label per design)")
        if not self.labels:
            labels = tuple(", ".join(f"{k} = {v}" for k, v in d.items()) for d in self.designs)
            object.__setattr__(self, "labels", labels)

    def resolve(self, params: ParameterSet | None) -> tuple[Scenario, ParameterSet | None]:
        """The case's scenario and parameter set (a scenario file's overrides, then :attr:`overrides`, applied
        to ``params``; ``params`` itself when there are none)."""
        scenario = self.scenario
        if self.parameter_set:
            from .. import params as registry

            params = registry.load(self.parameter_set)
        if not isinstance(scenario, Scenario):
            from ..io import load_scenario

            spec = load_scenario(scenario)
            scenario, params = spec.scenario, spec.params
        if self.duration is not None:
            scenario = dataclasses.replace(scenario, duration=self.duration)
        if self.overrides:
            if params is None:
                raise H2loopError(f"case {self.name!r}: overrides {sorted(self.overrides)} need a parameter set")
            params = params.with_overrides(dict(self.overrides))
        return scenario, params

    @property
    def system_key(self) -> tuple:
        """Cases with equal keys run on the same built system."""
        scenario = None if isinstance(self.scenario, Scenario) else str(self.scenario)
        return self.parameter_set, scenario, tuple(sorted((k, repr(v)) for k, v in self.overrides.items()))


@dataclasses.dataclass(frozen=True)
class CaseRun:
    """The runs of one case: the trajectory (a leading design axis when the case has designs), the designs'
    labels, the plant parameters of each design (batched; None when the case varies only the controllers or
    nothing) and the parameter set the case ran with."""

    case: Case
    trajectory: Trajectory
    plant_params: object = None
    params: ParameterSet | None = None
    system: System | None = None
    wall_s: float = 0.0
    """Wall time of the run, compilation included unless the case is :attr:`Case.warm`."""
    cpu_s: float = 0.0
    """CPU time of the run (process time), likewise."""

    @property
    def labels(self) -> tuple[str, ...]:
        return self.case.labels


def _stacked(system: System, params: ParameterSet | None, designs, tree: int):
    from .. import sim

    out = []
    for d in designs:
        if params is not None:
            params.with_overrides(d)  # range checks against the parameter set, with its error messages
        pp, cps = system.values_for(d)
        out.append(pp if tree == 0 else cps[0])
    return sim.stack(out)


def run_case(build: Callable[[ParameterSet | None], System], params: ParameterSet | None, case: Case,
             systems: dict | None = None) -> CaseRun:
    """Run ``case`` on the system ``build`` makes of its parameter set: every design in one
    :func:`h2loop.sim.batch` (a case without designs: one :func:`h2loop.sim.simulate`).

    ``systems``: built systems by :attr:`Case.system_key`, shared between the cases of a study (each built
    system compiles once). Only the parameter trees a design changes are batched: designs of ``plant.*`` keys
    stack the plant's parameters, designs of ``controller.*`` keys the first controller's.
    """
    from .. import sim

    scenario, params = case.resolve(params)
    systems = {} if systems is None else systems
    if case.system_key not in systems:
        systems[case.system_key] = build(params)
    system = systems[case.system_key]
    ctrls = system.controllers if case.controlled else None
    pp = cps = None
    if case.controller_params is not None:
        cps = case.controller_params
    elif case.designs:
        keys = {k for d in case.designs for k in d}
        pp = _stacked(system, params, case.designs, 0) if any(k.startswith("plant.") for k in keys) else None
        cps = _stacked(system, params, case.designs, 1) if any(k.startswith("controller.") for k in keys) else None
        if pp is None and cps is None:
            raise H2loopError(f"case {case.name!r}: designs {sorted(keys)} set no plant.* or controller.* key")

    def once():
        if pp is None and cps is None:
            return sim.simulate(system.plant, ctrls, scenario, segment=case.segment)
        if case.segment is not None:
            raise H2loopError(f"case {case.name!r}: segment applies to a case without designs")
        return sim.batch(system.plant, ctrls, scenario, plant_params=pp, controller_params=cps)

    if case.warm:
        once()
    t0, c0 = time.perf_counter(), time.process_time()
    traj = once()
    return CaseRun(case, traj, pp, params, system, time.perf_counter() - t0, time.process_time() - c0)

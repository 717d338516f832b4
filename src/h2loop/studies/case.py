"""A study's cases: named families of runs, each one scenario and its designs, run through the library.

A :class:`Case` is what PyBaMM's ``BatchStudy`` calls one experiment with its permutations: a
:class:`~h2loop.core.scenario.Scenario` (or a scenario file) and the designs to run it with, each design a set
of parameter-set overrides (``{"plant.stack.cells": 30}``). :func:`run_case` runs every design of a case as one
vmapped :func:`h2loop.sim.batch` (a case without designs is one :func:`h2loop.sim.simulate`) and returns a
:class:`CaseRun`, the typed result the study measures.
"""

from __future__ import annotations

import dataclasses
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
    labels : tuple of str
        One label per design, for figures and tables (default: the overrides written out).
    controlled : bool
        False runs the plant alone (its inputs from the scenario's signals), True with the system's controllers.
    duration : float, optional
        Replaces the scenario file's duration (e.g. a reduced run).
    section : str
        Where in the paper the case comes from ("Section 3.2, Figs. 4-6"), for the progress line and reports.
    """

    name: str
    scenario: Scenario | str | Path
    designs: tuple[Mapping[str, object], ...] = ()
    labels: tuple[str, ...] = ()
    controlled: bool = True
    duration: float | None = None
    section: str = ""

    def __post_init__(self):
        if self.labels and len(self.labels) != len(self.designs):
            raise H2loopError(f"case {self.name!r}: {len(self.labels)} labels for {len(self.designs)} designs "
                              "(give one label per design)")
        if not self.labels:
            labels = tuple(", ".join(f"{k} = {v}" for k, v in d.items()) for d in self.designs)
            object.__setattr__(self, "labels", labels)

    def resolve(self, params: ParameterSet | None) -> tuple[Scenario, ParameterSet | None]:
        """The case's scenario and parameter set (a scenario file's overrides applied to ``params``)."""
        scenario = self.scenario
        if isinstance(scenario, Scenario):
            if self.duration is not None:
                scenario = dataclasses.replace(scenario, duration=self.duration)
            return scenario, params
        from ..io import load_scenario

        spec = load_scenario(scenario)
        scenario = spec.scenario
        if self.duration is not None:
            scenario = dataclasses.replace(scenario, duration=self.duration)
        return scenario, spec.params


@dataclasses.dataclass(frozen=True)
class CaseRun:
    """The runs of one case: the trajectory (a leading design axis when the case has designs), the designs'
    labels, the plant parameters of each design (batched; None when the case varies only the controllers or
    nothing) and the parameter set the case ran with."""

    case: Case
    trajectory: Trajectory
    plant_params: object = None
    params: ParameterSet | None = None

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
             system: System | None = None) -> CaseRun:
    """Run ``case`` on the system ``build(params)``: every design in one :func:`h2loop.sim.batch`.

    ``system``: ``build(params)`` already built (reused unless the case's scenario file sets parameters).
    Only the parameter trees a design changes are batched: designs of ``plant.*`` keys stack the plant's
    parameters, designs of ``controller.*`` keys the first controller's.
    """
    from .. import sim

    scenario, case_params = case.resolve(params)
    if system is None or case_params is not params:
        system, params = build(case_params), case_params
    ctrls = system.controllers if case.controlled else None
    if not case.designs:
        return CaseRun(case, sim.simulate(system.plant, ctrls, scenario), None, params)
    keys = {k for d in case.designs for k in d}
    pp = _stacked(system, params, case.designs, 0) if any(k.startswith("plant.") for k in keys) else None
    cps = _stacked(system, params, case.designs, 1) if any(k.startswith("controller.") for k in keys) else None
    if pp is None and cps is None:
        raise H2loopError(f"case {case.name!r}: designs {sorted(keys)} set no plant.* or controller.* key")
    traj = sim.batch(system.plant, ctrls, scenario, plant_params=pp, controller_params=cps)
    return CaseRun(case, traj, pp, params)

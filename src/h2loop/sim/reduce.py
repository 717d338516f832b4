"""``batch_reduce``: many designs at once, a few numbers per design computed in the loop (no logged rows)."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping

import equinox as eqx
import jax
import numpy as np

from ..core.compiler import BATCH_COMPILER_OPTIONS
from ..core.errors import H2loopError, ParameterError
from ..core.scenario import Scenario
from .engine import STATUS_MESSAGES, run_reduced
from .reductions import make_reductions, plant_output_labels, window_bounds
from .simulate import _loop_arg, _prepare, _strong

__all__ = ["batch_reduce", "Reduced"]


@dataclasses.dataclass(frozen=True)
class Reduced:
    """Reductions of a batch run, per design.

    Attributes
    ----------
    values : dict
        ``{(column label, reduction): array of shape (N,)}``, e.g. ``values["speed [m/s]", "max"]``; a windowed
        one under ``(label, reduction, a, b)``.
    status : numpy.ndarray
        Per design, a :class:`~h2loop.core.SolverStatus` code (0 = ok); a failed design's values are NaN.
    meta : dict
        Tick, solver, ticks, wall time and, per design, the failure time (NaN for none).
    """

    values: dict
    status: np.ndarray
    meta: dict

    def __getitem__(self, key) -> np.ndarray:
        return self.values[key]

    def messages(self) -> list[str]:
        """What each design's status means."""
        return [STATUS_MESSAGES.get(int(s), f"unknown status {s}") for s in self.status]


@eqx.filter_jit(compiler_options=BATCH_COMPILER_OPTIONS)
def _run(plant, controllers, signals, pp, cps, plan, axes):
    return jax.vmap(lambda a, b: run_reduced(plant, controllers, signals, a, b, plan), in_axes=axes)(pp, cps)


def _check_windows(red, plan) -> None:
    """Refuse a window that holds no sample of the run (its max, min or mean would not exist)."""
    t = np.arange(plan.n_ticks + 1) * plan.tick
    for key, w in zip(red.keys, red.windows, strict=True):
        a, b = window_bounds(w)
        if not np.any((t >= a) & (t < b)):
            raise ParameterError(f"reductions[{key[0]!r}]", key[1:], f"a window holding at least one sample time "
                                 f"of the run (0 ... {plan.n_ticks * plan.tick:g} s every {plan.tick:g} s)")


def batch_reduce(plant, controller=None, scenario: Scenario | None = None, reductions: Mapping | None = None, *,
                 plant_params=None, controller_params=None) -> Reduced:
    """Run N designs at once (as :func:`~h2loop.sim.batch`) and return only the requested reductions.

    Parameters
    ----------
    plant, controller, scenario, plant_params, controller_params
        As for :func:`~h2loop.sim.batch` (a leading axis of length N on the batched parameters).
    reductions : mapping
        ``{column label: reduction or sequence of reductions}``, each one of ``"max"``, ``"min"``, ``"mean"``,
        ``"final"``, ``"integral"``, ``"sample_mean"`` over every tick's sample, or ``(op, a, b)`` for a max,
        min or sample mean over the window ``[a, b)`` [s] (definitions in :mod:`h2loop.sim.reductions`),
        e.g. ``{"speed [m/s]": ("max", ("sample_mean", 110.0, 120.0)), "stack power [W]": "integral"}``. A
        column is a logged one or any output of the plant (evaluated in the loop). The scenario's
        ``log_interval`` is ignored: no rows are logged.

    Returns
    -------
    Reduced
        ``values[(label, reduction)]`` of shape (N,), and each design's status.
    """
    if scenario is None:
        raise H2loopError("batch_reduce() needs a scenario")
    if plant_params is None and controller_params is None:
        raise H2loopError("batch_reduce() needs batched plant_params and/or controller_params")
    scenario = dataclasses.replace(scenario, log_interval=None)
    ctrls, plan, pp, cps = _prepare(plant, controller, scenario, plant_params, controller_params)
    red = make_reductions(reductions, plan.columns, plant_output_labels(plant))
    _check_windows(red, plan)
    plan = dataclasses.replace(plan, batched=True, reductions=red)
    axes = (0 if plant_params is not None else None, 0 if controller_params is not None else None)
    t0 = time.perf_counter()
    vals, status, fail = _run(_loop_arg(plant), _loop_arg(ctrls), _strong(dict(scenario.signals)), pp, cps, plan,
                              axes)
    vals, status, fail = np.asarray(vals), np.asarray(status), np.asarray(fail)
    wall = time.perf_counter() - t0
    vals = np.where(status[:, None] == 0, vals, np.nan)
    meta = {"tick [s]": plan.tick, "solver": plan.method, "ticks": plan.n_ticks, "wall time [s]": wall,
            "fail_time [s]": np.where(fail >= 0, fail * plan.tick, np.nan)}
    return Reduced({k: vals[:, i] for i, k in enumerate(red.keys)}, status, meta)

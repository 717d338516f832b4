"""The fuel-cell pedal-assist bicycle of parameter set ``hung2020``: plant, PAS/PI controller, grade schedule.

``build(params)`` connects the four components of :mod:`h2loop.models.ebike` (stack, converter, hub motor,
bicycle with rider), each bound from its declared ``plant.*`` keys, and binds the
:class:`~h2loop.controllers.pas_pi.PasPI` controller from its ``controller.*`` keys and the plant constants it
declares (K_b, R_a, R_w, L_c, F_h). The default ``grade`` signal is flat (G = 0); the slope scenarios replace
it with the staircase :func:`slope_staircase` (0 → 1.7 % at 40 s → 2.6 % at 80 s).

:func:`summarize` computes the reference specification's metrics (section 2, "Metrics") from the logged
samples: window means over [35, 40), [75, 80), [115, 120) and [110, 120) s, maxima over the whole run and
the flat maximum speed over [30, 40) s, the speed drops ``1 − v_stage / v_max,flat`` and the final values.
"""

from __future__ import annotations

import numpy as np

from ..controllers.pas_pi import PasPI
from ..core.declare import Binding, make
from ..core.signal import Constant, Steps
from ..core.trajectory import Trajectory
from ..models.ebike import COMPONENTS, ebike
from ..sim.outputs import output_columns
from .base import System

__all__ = ["build", "binding", "summarize", "metrics", "metric_reductions", "slope_staircase", "with_outputs",
           "WINDOWS", "OVERVIEW"]

WINDOWS = {"flat": (35.0, 40.0), "grade 1.7 %": (75.0, 80.0), "grade 2.6 %": (115.0, 120.0),
           "sweep": (110.0, 120.0)}
"""Averaging windows [s] of the reference specification (half-open ``[a, b)``)."""
FLAT_MAX_WINDOW = (30.0, 40.0)
MEANS = ("stack power [W]", "stack current [A]", "propulsion force [N]", "speed [m/s]",
         "hydrogen flow [lpm]", "hydrogen flow [SLPM]", "air flow [lpm]", "air flow [SLPM]")
OVERVIEW = ("speed [m/s]", "distance [m]", "stack power [W]", "propulsion force [N]", "armature current [A]",
            "converter ratio [-]", "hydrogen flow [lpm]", "air flow [lpm]", "grade [-]")


def slope_staircase(times=(0.0, 40.0, 80.0), values=(0.0, 0.017, 0.026)) -> Steps:
    """The paper's Fig. 10 grade schedule: 0 for t < 40 s, 1.7 % until 80 s, then 2.6 %."""
    return Steps(list(times), list(values))


def binding() -> Binding:
    """Parameter-set keys → leaves of the e-bike's plant (tree 0) and PAS/PI (tree 1) pytrees."""
    parts = [(0, (name,), prefix, cls.parameters) for name, (cls, prefix) in COMPONENTS.items()]
    return Binding.of(parts + [(1, (), "controller", PasPI.parameters)])


def build(params) -> System:
    """The bicycle system of a ``hung2020``-like parameter set (flat road unless a scenario sets ``grade``).

    The plant logs only the stack voltage inside the engine (the controller's measurement); ``postprocess``
    (:func:`with_outputs`) adds every other output (stack current and power, propulsion force, flows, ...)
    evaluated on the logged samples, the same numbers at a fraction of the cost.
    """
    plant = ebike(params)
    ctrl = make(PasPI, params, "controller", sample_time=params["controller.sample_time"])
    return System(plant, (ctrl,), {"grade": Constant(0.0)}, overview=OVERVIEW, summarize=summarize,
                  postprocess=lambda traj: with_outputs(traj, plant),
                  postprocess_batch=lambda traj, pp: with_outputs(traj, plant, pp),
                  summarize_batch=lambda traj: metrics(traj.columns), reductions=metric_reductions,
                  binding=binding())


def with_outputs(traj: Trajectory, plant, params=None) -> Trajectory:
    """``traj`` with every component output added as a column (:func:`~h2loop.sim.output_columns`).

    ``params`` are the plant parameters of the run (batched like the trajectory); default ``plant.params``.
    """
    cols = dict(traj.columns)
    for label, col in output_columns(plant, cols, params).items():
        cols.setdefault(label, col)
    return Trajectory(cols, traj.status, dict(traj.meta))


def _window(t, a, b):
    tol = 1e-9 * max(1.0, abs(b))
    return (t >= a - tol) & (t < b - tol)


def metrics(columns, windows=None, flat_max_window=FLAT_MAX_WINDOW) -> dict:
    """The specification's metrics from logged columns (arrays; a leading design axis is allowed).

    Parameters
    ----------
    columns : mapping of label to array
        A trajectory's columns.
    windows : mapping of str to (float, float), optional
        Averaging windows ``[a, b)`` [s] by name; default :data:`WINDOWS`. Names starting with ``"grade"``
        also give the speed drop ``1 − v_window / v_max,flat``.
    flat_max_window : (float, float)
        Window of the flat maximum speed [s].

    Windows that the run does not cover completely are left out. Returns ``{name: float or array}``.
    """
    windows = WINDOWS if windows is None else windows
    t = np.asarray(columns["time [s]"])
    t1 = t if t.ndim == 1 else t[0]
    end = t1[-1]
    out = {}
    for key in ("distance [m]", "speed [m/s]", "stack energy [J]", "hydrogen used [mol]"):
        out[f"final {key}"] = np.asarray(columns[key])[..., -1]
    out["max speed [m/s]"] = np.max(columns["speed [m/s]"], axis=-1)
    out["max propulsion force [N]"] = np.max(columns["propulsion force [N]"], axis=-1)
    out["max stack power [W]"] = np.max(columns["stack power [W]"], axis=-1)
    vmax_flat = None
    if end >= flat_max_window[1] - 1e-9:
        m = _window(t1, *flat_max_window)
        vmax_flat = np.max(np.asarray(columns["speed [m/s]"])[..., m], axis=-1)
        out["max flat speed [30, 40) s [m/s]"] = vmax_flat
    for name, (a, b) in windows.items():
        m = _window(t1, a, b)
        if end < b - 1e-9 or not np.any(m):
            continue
        for key in MEANS:
            if key in columns:
                out[f"mean {key.split(' [')[0]} {name} [{key.split('[')[1]}"] = np.mean(
                    np.asarray(columns[key])[..., m], axis=-1)
        if vmax_flat is not None and name.startswith("grade"):
            v_stage = np.mean(np.asarray(columns["speed [m/s]"])[..., m], axis=-1)
            out[f"speed drop {name} [-]"] = 1.0 - v_stage / vmax_flat
    return out


def _one(v):
    return v


def _drop(v_stage, v_max_flat):
    return 1.0 - v_stage / v_max_flat


def metric_reductions(duration: float, windows=None, flat_max_window=FLAT_MAX_WINDOW) -> dict:
    """:func:`metrics` as running reductions of a run of ``duration`` [s] logging every tick:
    ``{metric: (keys, combine)}`` (:attr:`~h2loop.systems.base.System.reductions`).

    The same definitions as :func:`metrics` over the samples: finals, maxima over all samples and over the flat
    window, window means as sample means over ``[a, b)``, the speed drop from those two; windows the run does
    not cover are left out, as there.
    """
    windows = WINDOWS if windows is None else windows
    out = {f"final {key}": ((key, "final"),) for key in ("distance [m]", "speed [m/s]", "stack energy [J]",
                                                         "hydrogen used [mol]")}
    out |= {f"max {key}": ((key, "max"),) for key in ("speed [m/s]", "propulsion force [N]", "stack power [W]")}
    flat = None
    if duration >= flat_max_window[1] - 1e-9:
        flat = ("speed [m/s]", "max", *map(float, flat_max_window))
        out["max flat speed [30, 40) s [m/s]"] = (flat,)
    for name, (a, b) in windows.items():
        if duration < b - 1e-9:
            continue
        for key in MEANS:
            out[f"mean {key.split(' [')[0]} {name} [{key.split('[')[1]}"] = ((key, "sample_mean", a, b),)
        if flat is not None and name.startswith("grade"):
            out[f"speed drop {name} [-]"] = (("speed [m/s]", "sample_mean", a, b), flat)
    return {k: (keys, _one if len(keys) == 1 else _drop) for k, keys in out.items()}


def summarize(traj) -> dict:
    """:func:`metrics` of a single-run trajectory as plain floats (for ``summary.json``)."""
    return {k: float(v) for k, v in metrics(traj.columns).items()}

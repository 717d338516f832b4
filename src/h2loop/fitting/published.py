"""The hung2020 bicycle against the published numbers of Hung & Lim (2020), Figs. 4-10: the targets of the
``hung2020_fit`` fit and, for each number, the value of parameter set ``hung2020``, of ``hung2020_fit`` and the
published one.

The seven scenarios (:data:`CASES`) are the study's: the flat road (``scenarios/hung2020_flat.toml``) at k = 10,
30, 40 cells and at 1.0 / 3.5 bar hydrogen, and the grade staircase (``scenarios/hung2020_slope.toml``) without
and with PI speed control, all 120 s of RK4 at 1 ms. The metrics (:data:`METRICS`) are the study's too
(reference specification, section 2 "Metrics"): stack power and flows window means of the logged samples, forces
and speeds maxima over the run, distances final values, speed drops ``1 - v_stage / v_max,flat`` and gains
``100 (b / a - 1)`` in %. The fit file ``examples/fit/hung2020_fit.toml`` holds the same targets (a test keeps
the two equal); :func:`targets` gives them from the published numbers with the fit's weights.

``comparison_column()`` is what the hung2020 comparison shows as its second column.
"""

from __future__ import annotations

import tomllib
from importlib import resources

import jax.numpy as jnp
import numpy as np

from .targets import Stat, Target

__all__ = ["CASES", "METRICS", "DERIVED", "targets", "model_values", "comparison_column", "load_published"]

_FLAT = {"plant": {"stack": {"cells": 40.0, "fuel_pressure": 1.5}}, "controller": {"speed_control": False},
         "signals": {"grade": {"kind": "constant", "value": 0.0}},
         "simulation": {"duration": 120.0, "solver": "rk4", "step": 0.001}}
_SLOPE = _FLAT | {"signals": {"grade": {"kind": "steps", "times": [0.0, 40.0, 80.0], "values": [0.0, 0.017, 0.026]}}}
SCENARIOS = {"flat": _FLAT, "slope": _SLOPE}
"""The study's two scenario files (``scenarios/hung2020_flat.toml``, ``hung2020_slope.toml``) as data."""

CASES = {"k10": ("flat", {"plant.stack.cells": 10.0}), "k30": ("flat", {"plant.stack.cells": 30.0}),
         "k40": ("flat", {"plant.stack.cells": 40.0}), "1.0 bar": ("flat", {"plant.stack.fuel_pressure": 1.0}),
         "3.5 bar": ("flat", {"plant.stack.fuel_pressure": 3.5}),
         "slope": ("slope", {"controller.speed_control": False}),
         "slope PI": ("slope", {"controller.speed_control": True})}
"""Scenario label -> (scenario, numbers set for it)."""

_P, _F, _X, _V = "stack power [W]", "propulsion force [N]", "distance [m]", "speed [m/s]"
_SWEEP = (110.0, 120.0)
_STAGES = {"flat": (35.0, 40.0), "g17": (75.0, 80.0), "g26": (115.0, 120.0)}
_FLAT_MAX = Stat(_V, "max", (30.0, 40.0))

METRICS = {
    "power_k10": (Stat(_P, "mean", _SWEEP, "k10"), None),
    "power_k30": (Stat(_P, "mean", _SWEEP, "k30"), None),
    "power_k40": (Stat(_P, "mean", _SWEEP, "k40"), None),
    "force_k10": (Stat(_F, "max", None, "k10"), None),
    "force_k40": (Stat(_F, "max", None, "k40"), None),
    "distance_gain_k30_k40": (Stat(_X, "final", None, "k40"), Stat(_X, "final", None, "k30")),
    "velocity_gain_k30_k40": (Stat(_V, "max", None, "k40"), Stat(_V, "max", None, "k30")),
    "power_p10": (Stat(_P, "mean", _SWEEP, "1.0 bar"), None),
    "power_p35": (Stat(_P, "mean", _SWEEP, "3.5 bar"), None),
    "force_p10": (Stat(_F, "max", None, "1.0 bar"), None),
    "force_p35": (Stat(_F, "max", None, "3.5 bar"), None),
    "distance_gain_pressure": (Stat(_X, "final", None, "3.5 bar"), Stat(_X, "final", None, "1.0 bar")),
    "velocity_gain_pressure": (Stat(_V, "max", None, "3.5 bar"), Stat(_V, "max", None, "1.0 bar")),
    "speed_drop_g17": (Stat(_V, "mean", _STAGES["g17"], "slope"), Stat(_V, "max", (30.0, 40.0), "slope")),
    "speed_drop_g26": (Stat(_V, "mean", _STAGES["g26"], "slope"), Stat(_V, "max", (30.0, 40.0), "slope")),
    **{f"{q}_pi_{s}": (Stat(col, "mean", w, "slope PI"), None) for s, w in _STAGES.items()
       for q, col in (("power", _P), ("air", "air flow [lpm]"), ("fuel", "hydrogen flow [lpm]"))},
}
"""Published key (``hung2020_published.toml``) -> (statistic, reference of its gain or None): Figs. 4-10."""

DROPS = ("speed_drop_g17", "speed_drop_g26")
"""Published as drops in %: the target is the gain ``-drop``."""
DERIVED = ("power_gain_k10_k30",)
"""Published numbers of Figs. 4-10 derived from others (not fitted twice): the k = 10 -> 30 power gain."""
GAIN_WEIGHT = 0.01
"""Weight of a gain or drop per percentage point: a gain states a ratio (``b / a = 1 + gain / 100``), so 1 pp
is 1 % of it, weighted as a relative error of an absolute number."""


def load_published() -> dict:
    """The published numbers ``{key: {"quantity", "value", "unit", "source", ...}}`` (the study's data file)."""
    text = resources.files("h2loop.studies").joinpath("data/hung2020_published.toml").read_text()
    return tomllib.loads(text)


def targets(pub: dict | None = None) -> dict:
    """The fit's targets, ``key -> Target``: each published number of Figs. 4-10 but :data:`DERIVED`.

    Absolute numbers are weighted by ``1 / |value|`` (the residual is the relative error), gains and drops by
    :data:`GAIN_WEIGHT` per percentage point.
    """
    pub = load_published() if pub is None else pub
    out = {}
    for key, (stat, ref) in METRICS.items():
        value = float(pub[key]["value"])
        if ref is None:
            out[key] = Target(stat, value, 1.0 / abs(value))
        else:
            out[key] = Target(stat, -value if key in DROPS else value, GAIN_WEIGHT, ref)
    return out


def cases(params: str, base=None) -> dict:
    """``label -> Case`` of :data:`CASES` for parameter set ``params`` (a registered name, or a ``.toml`` file
    relative to ``base``): two builds, so two batches (five flat designs, two on the slope)."""
    from ..io.scenario_file import scenario_from_dict
    from ..run import prepare
    from .cases import Case

    built = {s: prepare(scenario_from_dict({"params": params} | d, name=f"hung2020 {s}", base=base))
             for s, d in SCENARIOS.items()}
    return {label: Case(*built[s], dict(fixed)) for label, (s, fixed) in CASES.items()}


def model_values(params: str, base=None) -> dict:
    """The model's value of every published number of Figs. 4-10 (:data:`METRICS`, :data:`DERIVED`) and the
    nominal efficiency (Table 2), for parameter set ``params`` (as :func:`cases`); None where undefined."""
    import jax

    from .problem import make_cases_problem

    prob = make_cases_problem(cases(params, base), {}, targets=targets())
    stats = np.asarray(jax.jit(prob.statistics)(jnp.zeros(0)))
    out = {key: float(-v if key in DROPS else v) for key, v in zip(prob.targets, stats, strict=True)}
    p10, p30 = out["power_k10"], out["power_k30"]
    out["power_gain_k10_k30"] = 100.0 * (p30 / p10 - 1.0) if p10 > 0 else None
    out["nominal_efficiency"] = _nominal_efficiency(params, base)
    return out


def _nominal_efficiency(params: str, base) -> float:
    from .. import params as registry
    from ..models import pem_stack as pem

    ps = registry.resolve(params, base)
    sp = {k.split(".")[-1]: v for k, v in ps.values("plant.stack.").items()}
    return 100.0 * float(pem.efficiency(pem.cell_voltage(0.978, sp), sp))


def comparison_column(pub: dict | None = None, fitted: str = "hung2020_fit", base: str = "hung2020") -> dict:
    """For each published number of Figs. 4-10 and Table 2's nominal efficiency: ``key -> {"quantity",
    "unit", "source", "published", "hung2020", "hung2020_fit"}`` (model values None where undefined).

    Runs the seven scenarios for both sets (two batches each, about 20 s of CPU with compilation).
    """
    pub = load_published() if pub is None else pub
    ours, theirs = model_values(base), model_values(fitted)
    keys = [k for k in pub if k in ours]
    return {k: {"quantity": pub[k]["quantity"], "unit": pub[k]["unit"], "source": pub[k]["source"],
                "published": float(pub[k]["value"]), base: ours[k], fitted: theirs[k]} for k in keys}

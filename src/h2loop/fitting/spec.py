"""Fit files (TOML): a scenario, measured data, the parameters to fit and the columns to match.

Format::

    scenario = "flat.toml"          # relative to the fit file; any scenario h2loop runs
    data = "ride.csv"               # CSV or Parquet with "time [s]" and the measured columns
    description = "coast-down of my bicycle"
    name = "my_bicycle"             # optional: name of the fitted parameter set (default: <set>_fitted)
    [set]                           # optional overrides of the scenario, as in sweep files
    "simulation.duration" = 60.0
    [free."plant.bike.drag_area"]   # parameters to fit; bounds default to the parameter set's range
    start = 0.4                     # default: the scenario's value
    min = 0.1                       # optional, within the parameter's valid range
    max = 1.5
    [match."speed [m/s]"]           # trajectory columns compared with the data (interpolated to its times)
    weight = 1.0                    # residual = weight * (simulated - measured)
    [target."final distance"]       # scalar targets on summary numbers of the run (optional)
    column = "distance [m]"
    statistic = "final"             # final | mean | max | min of the logged column
    window = [110.0, 120.0]         # optional: mean/max/min over the logged samples a <= t < b [s]
    value = 1000.0
    weight = 0.01                   # residual = weight * (statistic - value)
    relative_to = {column = "distance [m]", scenario = "k30"}   # optional: value is the gain in %,
                                    # 100 (statistic / reference - 1), of the statistic over this one
    scenario = "k40"                # with [scenarios]: which scenario's run
    [scenarios.k30]                 # optional: several scenarios in one fit, each with its own overrides;
    scenario = "flat.toml"          # [set] above applies to all of them, theirs on top; cases that differ
    set = {"plant.stack.cells" = 30.0}  # only in numbers of the system run as one vmapped batch
    [options]
    starts = 1                      # > 1: a Latin hypercube of starts within the bounds, solved vmapped
    seed = 0
    max_steps = 200                 # Levenberg-Marquardt iterations
    rtol = 1e-8                     # convergence tolerances (relative/absolute) of the optimiser
    atol = 1e-10
    gradient = "forward"            # or "reverse" (h2loop.fitting.gradient); default forward, reverse on diffrax
    checkpoint = true               # reverse mode: jax.checkpoint around each tick (default true)
    adjoint = "recursive"           # reverse mode on tsit5/dopri5/kvaerno5: or "backsolve"

Everything is validated before anything runs: an unknown key gets a close-match suggestion, a value out of
range names the key, the value and the valid range.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Literal

import pydantic

from ..core.errors import ParameterError, ScenarioError, UnknownNameError
from ..core.tomlfile import read_toml
from ..io.scenario_file import ScenarioSpec, apply_overrides, flatten, scenario_from_dict
from . import targets as tg
from .gradient import Gradient
from .problem import MAIN

__all__ = ["FitSpec", "CaseSpec", "Free", "load_fit", "free_bounds", "MAX_STARTS"]

MAX_STARTS = 4096
"""Most starts of one multistart fit (each is one design of a vmapped solve)."""

_TOP = ("scenario", "scenarios", "data", "description", "name", "set", "free", "match", "target", "options")


class _Strict(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid")


class Free(_Strict):
    """``[free.KEY]``: start value and optional bounds of a fitted parameter."""

    start: float | None = None
    min: float | None = None
    max: float | None = None


class Match(_Strict):
    """``[match.COLUMN]``: the weight of that column's residuals."""

    weight: float = pydantic.Field(1.0, gt=0, le=1e12)


class Reference(_Strict):
    """``relative_to = {...}``: the statistic a target's gain is taken against."""

    column: str
    statistic: Literal["final", "mean", "max", "min"] = "final"
    window: tuple[float, float] | None = None
    scenario: str | None = None


class Target(Reference):
    """``[target.NAME]``: a summary number of a run (a statistic of one column) and the value it should take."""

    value: float = pydantic.Field(ge=-1e15, le=1e15)
    weight: float = pydantic.Field(1.0, gt=0, le=1e12)
    relative_to: Reference | None = None


class Case(_Strict):
    """``[scenarios.LABEL]``: one scenario of a fit over several, with its own overrides."""

    scenario: str
    set: dict = {}


class Options(_Strict):
    """``[options]``: multistart and the optimiser's limits."""

    starts: int = pydantic.Field(1, ge=1, le=MAX_STARTS)
    seed: int = pydantic.Field(0, ge=0, le=2**63 - 1)
    max_steps: int = pydantic.Field(200, ge=1, le=100_000)
    rtol: float = pydantic.Field(1e-8, gt=0, le=1)
    atol: float = pydantic.Field(1e-10, gt=0, le=1)
    gradient: Literal["forward", "reverse"] | None = None
    checkpoint: pydantic.StrictBool | None = None
    adjoint: Literal["recursive", "backsolve"] | None = None

    def as_gradient(self) -> Gradient:
        """The differentiation options (checked against each other)."""
        return Gradient(self.gradient, self.checkpoint, self.adjoint)


class _Head(_Strict):
    scenario: str | None = None
    scenarios: dict[str, Case] = {}
    data: str | None = None
    description: str = ""
    name: str | None = pydantic.Field(None, pattern=r"^[A-Za-z0-9_\-]+$")
    set: dict = {}
    free: dict[str, Free]
    match: dict[str, Match] = {}
    target: dict[str, Target] = {}
    options: Options = Options()


_TYPE_WORDS = {"dict_type": "must be a table", "model_type": "must be a table", "string_type": "is not a string",
               "float_type": "is not a number", "int_type": "is not a whole number",
               "float_parsing": "is not a number", "int_parsing": "is not a whole number",
               "int_from_float": "is not a whole number"}
_MODELS = {"free": Free, "match": Match, "target": Target, "options": Options, "scenarios": Case}


@dataclasses.dataclass(frozen=True)
class CaseSpec:
    """One scenario of a fit: its file, the overrides of the fit file applied to it, and the validated result."""

    path: Path
    overrides: dict  # the fit file's [set], then the case's own set
    spec: ScenarioSpec


@dataclasses.dataclass(frozen=True)
class FitSpec:
    """A validated fit file: its scenarios, the data file, the free parameters with bounds, matches, targets."""

    path: str
    text: str
    base: ScenarioSpec  # the data's scenario, or the first of [scenarios]
    data_path: Path | None
    free: dict  # key -> (start, lo, hi), lo/hi may be +-inf
    match: dict  # column -> weight
    targets: dict  # name -> Target (h2loop.fitting.targets)
    options: Options
    description: str
    cases: dict = dataclasses.field(default_factory=dict)  # label -> CaseSpec
    main: str | None = MAIN  # label of the scenario the data are matched against
    name: str | None = None  # of the fitted parameter set (default: <set>_fitted)


def load_fit(path, overrides: dict | None = None) -> FitSpec:
    """Read and completely validate a fit file, the scenarios it names and every free parameter's range."""
    path = Path(path)
    data, text = read_toml(path, "fit file")
    data = apply_overrides(data, overrides or {})
    for key in data:
        if key not in _TOP:
            raise UnknownNameError("top-level key of a fit file", key, _TOP)
    head = _validate(path, data)
    if head.scenario is None and not head.scenarios:
        raise ScenarioError(f"{path.name}: needs 'scenario = \"FILE\"' or [scenarios.LABEL] tables")
    if head.match and head.data is None:
        raise ScenarioError(f"{path.name}: [match] compares columns with measured data: give 'data = \"FILE\"'")
    if head.data is not None and not head.match:
        raise ScenarioError(f"{path.name}: 'data' needs at least one [match.\"COLUMN\"] table")
    if head.data is not None and head.scenario is None:
        raise ScenarioError(f"{path.name}: 'data' is matched against 'scenario = \"FILE\"': give it")
    if not head.match and not head.target:
        raise ScenarioError(f"{path.name}: needs at least one [match.\"COLUMN\"] (with 'data') or "
                            "[target.\"NAME\"] table")
    if MAIN in head.scenarios and head.scenario is not None:
        raise ParameterError(f"scenarios.{MAIN}", MAIN, "another label (it names the top-level scenario)")
    data_path = None
    if head.data is not None:
        data_path = (path.parent / head.data).resolve()
        if not data_path.is_file():
            raise ParameterError("data", head.data, f"an existing CSV or Parquet file (looked for "
                                 f"{data_path.name} next to the fit file)")
    given = ({MAIN: Case(scenario=head.scenario)} if head.scenario is not None else {}) | head.scenarios
    cases = {label: _case(path, label, c, head.set) for label, c in given.items()}
    base = next(iter(cases.values())).spec
    names = {c.spec.params.name for c in cases.values()}
    if len(names) > 1:
        raise ScenarioError(f"{path.name}: the scenarios of one fit must use one parameter set (they use "
                            f"{', '.join(sorted(names))})")
    if not head.free:
        raise ScenarioError(f"{path.name}: needs at least one [free.\"KEY\"] table")
    free = {key: free_bounds(base.params, key, f) for key, f in head.free.items()}
    match = {col: m.weight for col, m in head.match.items()}
    targets = {name: _target(t) for name, t in head.target.items()}
    head.options.as_gradient()
    return FitSpec(str(path), text, base, data_path, free, match, targets, head.options, head.description, cases,
                   MAIN if head.scenario is not None else None, head.name)


def _case(path: Path, label: str, case: Case, common: dict) -> CaseSpec:
    where = "scenario" if label == MAIN else f"scenarios.{label}.scenario"
    scen_path = (path.parent / case.scenario).resolve()
    if not scen_path.is_file():
        raise ParameterError(where, case.scenario, f"an existing scenario file (looked for {scen_path.name} "
                             "next to the fit file)")
    scen_data, scen_text = read_toml(scen_path, "scenario file")
    sets = dict(flatten(common)) | dict(flatten(case.set))
    spec = scenario_from_dict(apply_overrides(scen_data, sets), source=scen_text, name=scen_path.name,
                              base=scen_path.parent)
    return CaseSpec(scen_path, sets, spec)


def _target(t: Target) -> tg.Target:
    def stat(r):
        return None if r is None else tg.Stat(r.column, r.statistic, r.window, r.scenario)

    return tg.Target(stat(t), t.value, t.weight, stat(t.relative_to))


def _validate(path: Path, data: dict) -> _Head:
    try:
        return _Head.model_validate(data)
    except pydantic.ValidationError as e:
        err = e.errors()[0]
        loc = ".".join(str(x) for x in err["loc"])
        if err["type"] == "extra_forbidden":
            model = _MODELS.get(loc.split(".")[0], _Head)
            stem = loc.rsplit(".", 1)[0] + "." if "." in loc else ""
            raise UnknownNameError("key", loc, [stem + f for f in model.model_fields]) from None
        if err["type"] == "missing":
            raise ScenarioError(f"{path.name}: needs '{loc}'") from None
        if err["type"] in _TYPE_WORDS:
            raise ScenarioError(f"{loc} = {err.get('input')!r} {_TYPE_WORDS[err['type']]}") from None
        ctx = err.get("ctx", {})
        valid = " and ".join(f"{sym} {ctx[op]}" for op, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"),
                                                               ("le", "<=")) if op in ctx)
        raise ParameterError(loc, err.get("input"), valid or err["msg"]) from None


def free_bounds(params, key: str, free: Free) -> tuple[float, float, float]:
    """``(start, lo, hi)`` of a free parameter: bounds within its valid range, the start strictly inside."""
    p = params.parameter(key)  # unknown key -> close-match suggestion
    if p.choices is not None or isinstance(p.value, bool | str | list) or p.integer:
        raise ParameterError(f"free.{key}", p.value, "a real-valued parameter (not a choice, flag, integer "
                             "or table)")
    lo = -math.inf if p.min is None else float(p.min)
    hi = math.inf if p.max is None else float(p.max)
    for name, v in (("min", free.min), ("max", free.max), ("start", free.start)):
        if v is not None and not math.isfinite(v):
            raise ParameterError(f"free.{key}.{name}", v, "a finite number")
        if v is not None:
            p.check(v, f"free.{key}.{name}")
    lo = lo if free.min is None else free.min
    hi = hi if free.max is None else free.max
    if not lo < hi:
        raise ParameterError(f"free.{key}.max", hi, f"> its min {lo:g}")
    start = float(p.value) if free.start is None else free.start
    if not lo < start < hi:
        raise ParameterError(f"free.{key}.start", start, f"strictly between the bounds ({lo:g}, {hi:g}); "
                             "give start (or min/max) in the [free] table")
    return start, lo, hi

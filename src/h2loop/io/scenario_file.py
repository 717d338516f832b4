"""Scenario files (TOML) validated into a runnable :class:`ScenarioSpec` before anything runs.

Format::

    params = "hung2020"            # parameter set (required): a registered name, or a .toml file relative
                                   # to this file ("my_set.toml", e.g. one written by h2loop fit); the set
                                   # names the system
    description = "one line"
    [plant.stack]                  # overrides of any plant.* / controller.* / analysis.* key of the set
    cells = 40
    [signals.grade]                # replaces the system's default signal of that name
    kind = "steps"                 # constant | step | steps | ramp | piecewise_linear | table (a file column);
                                   # route | distance_steps (by distance, io/route_signal.py)
    times = [0.0, 40.0, 80.0]
    values = [0.0, 0.017, 0.026]
    [initial]                      # initial states by name
    speed = 0.0
    [simulation]
    duration = 120.0
    solver = "rk4"                 # rk4 | tsit5 | dopri5 | kvaerno5
    step = 0.001
    log_interval = 0.01
    [[simulation.groups]]          # multirate (composite plants): these components with their own solver
    components = ["reformer"]
    solver = "rosenbrock"
    rtol = 1e-6

``--set KEY=VALUE`` overrides any key with the same validation (``plant.stack.cells=30``,
``simulation.duration=60``, ``signals.grade.values=[0,0.01,0.02]``). A mistyped key gets a close-match
suggestion; an out-of-range value names the key, the value and the valid range.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import math
import reprlib
import tomllib
from pathlib import Path
from typing import Literal

import pydantic

from .. import params as param_registry
from ..core.errors import ParameterError, ScenarioError, UnknownNameError
from ..core.parameters import ParameterSet
from ..core.scenario import SOLVERS, Scenario, SolverOptions
from ..core.signal import Constant, PiecewiseLinear, Ramp, Step, Steps
from ..core.tomlfile import check_depth, read_toml

__all__ = ["ScenarioSpec", "load_scenario", "parse_overrides", "apply_overrides", "flatten"]

_TOP = ("params", "description", "plant", "controller", "analysis", "signals", "initial", "simulation")


class _Strict(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid", strict=True)


class GroupSection(_Strict):
    """``[[simulation.groups]]``: components of a composite advanced by their own solver (multirate).

    Types and defaults only: the ranges are :data:`h2loop.core.scenario.BOUNDS`, checked by ``SolverOptions``.
    """

    components: list[str] = pydantic.Field(min_length=1)
    solver: Literal[SOLVERS] = "rk4"  # type: ignore[valid-type]
    step: float = 1e-3
    rtol: float = 1e-8
    atol: float = 1e-10
    max_steps: int = 4096


class SimulationSection(_Strict):
    """``[simulation]``: duration, solver, tolerances and logging; ``[[simulation.groups]]`` for multirate.

    Types and defaults only: the ranges are :data:`h2loop.core.scenario.BOUNDS`, checked by ``SolverOptions``
    and ``Scenario``.
    """

    duration: float
    solver: Literal[SOLVERS] = "rk4"  # type: ignore[valid-type]
    step: float = 1e-3
    rtol: float = 1e-8
    atol: float = 1e-10
    max_steps: int = 4096
    log_interval: float | None = None
    groups: list[GroupSection] = []


class SignalSection(_Strict):
    """``[signals.NAME]``: one schedule."""

    kind: Literal["constant", "step", "steps", "ramp", "piecewise_linear"]
    value: float | None = None
    time: float | None = None
    before: float | None = None
    after: float | None = None
    times: list[float] | None = None
    values: list[float] | None = None
    start: float | None = None
    slope: float | None = None
    initial: float = 0.0
    stop: float | None = None
    unit: str | None = None


SIGNAL_LIMIT = 1e12
"""Largest magnitude of a number in a signal table or of an initial state (SI units): beyond it a run or its
figure overflows."""

_NEEDS = {"constant": ("value",), "step": ("time", "before", "after"), "steps": ("times", "values"),
          "ramp": ("start", "slope"), "piecewise_linear": ("times", "values")}


def _signal(name, s: SignalSection):
    for field in _NEEDS[s.kind]:
        if getattr(s, field) is None:
            raise ScenarioError(f"signals.{name}: kind {s.kind!r} needs '{field}'")
    allowed = set(_NEEDS[s.kind]) | {"kind", "unit"} | ({"initial", "stop"} if s.kind == "ramp" else set())
    extra = [f for f in s.model_fields_set if f not in allowed]
    if extra:
        raise ScenarioError(f"signals.{name}: kind {s.kind!r} does not take {sorted(extra)}; it takes "
                            + ", ".join(sorted(allowed - {'kind'})))
    _check_signal_numbers(name, s)
    try:
        if s.kind == "constant":
            return Constant(s.value)
        if s.kind == "step":
            return Step(s.time, s.before, s.after)
        if s.kind == "ramp":
            return Ramp(s.start, s.slope, s.initial, s.stop)
        cls = Steps if s.kind == "steps" else PiecewiseLinear
        return cls(s.times, s.values)
    except ParameterError as e:
        raise ParameterError(f"signals.{name}.{e.name}", e.value, e.valid) from None


def _check_signal_numbers(name, s: SignalSection):
    """Every number of a signal finite and within :data:`SIGNAL_LIMIT`; a ramp's stop not before its start."""
    for field in ("value", "time", "before", "after", "times", "values", "start", "slope", "initial", "stop"):
        v = getattr(s, field)
        for i, x in enumerate(v if isinstance(v, list) else [v]):
            if x is not None and not (math.isfinite(x) and abs(x) <= SIGNAL_LIMIT):
                key = f"signals.{name}.{field}" + (f"[{i}]" if isinstance(v, list) else "")
                raise ParameterError(key, x, f"a finite number with |x| <= {SIGNAL_LIMIT:g}")
    if s.kind == "ramp" and s.stop is not None and s.start is not None and s.stop < s.start:
        raise ParameterError(f"signals.{name}.stop", s.stop, f">= its start ({s.start:g} s)")


@dataclasses.dataclass(frozen=True)
class ScenarioSpec:
    """A validated scenario file: the parameter set with overrides, the scenario and the file's text."""

    params: ParameterSet
    scenario: Scenario
    signals: dict
    description: str
    source: str
    distance_signals: dict = dataclasses.field(default_factory=dict)
    files: tuple = ()
    """``(label, file name, sha256 of its bytes)`` of every file the scenario reads besides itself: route and table
    files of its signals (label ``signals.NAME``) and a parameter-set file (label ``params``); a sweep's
    fingerprint hashes them, so that editing a route file makes a reused sweep folder refuse."""


def parse_overrides(items) -> dict:
    """``["a.b=1", "c=true"]`` → ``{"a.b": 1, "c": True}``; values are TOML literals, else strings."""
    out = {}
    for item in items or ():
        if "=" not in item:
            raise ScenarioError(f"--set {item!r}: expected KEY=VALUE, e.g. plant.stack.cells=30")
        key, raw = item.split("=", 1)
        key = key.strip()
        if not key:
            raise ScenarioError(f"--set {item!r}: the key is empty")
        try:
            value = tomllib.loads(f"v = {raw.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw.strip()
        out[key] = value
    return out


def apply_overrides(data: dict, overrides: dict) -> dict:
    """Set dotted ``overrides`` into the nested file ``data`` (a copy).

    A table value is merged leaf by leaf (``{"simulation": {"duration": 5}}`` sets the duration and keeps the
    step and the log interval), as a dotted key would be: an override never drops a key it does not name.
    """
    import copy

    data = copy.deepcopy(data)
    for key, value in flatten(overrides):
        parts = key.split(".")
        node = data
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise ScenarioError(f"--set {key}: {p!r} is a value, not a table")
            node = nxt
        node[parts[-1]] = value
    return data


def flatten(d, prefix=""):
    """``(dotted key, value)`` of every leaf of a nested table."""
    for k, v in d.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from flatten(v, key)
        else:
            yield key, v


def _pydantic_error(section: str, e: pydantic.ValidationError, model) -> ScenarioError:
    err = e.errors()[0]
    loc = ".".join(str(x) for x in err["loc"])
    key = f"{section}.{loc}" if loc else section
    if err["type"] == "extra_forbidden":
        return UnknownNameError(f"key in [{section}]", key, [f"{section}.{f}" for f in model.model_fields])
    value = err.get("input")
    ctx = err.get("ctx") or {}
    rng = []
    for op, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if op in ctx:
            rng.append(f"{sym} {ctx[op]}")
    if rng:
        return ParameterError(key, value, " and ".join(rng))
    if err["type"] in ("float_type", "int_type", "float_parsing", "int_parsing"):
        return ScenarioError(f"{key} = {value!r} is not a number")
    if "expected" in ctx:
        return ParameterError(key, value, f"one of {ctx['expected']}")
    return ScenarioError(f"{key} = {value!r}: {err['msg']}")


_TABLES = {"plant": "[plant.stack]", "controller": "[controller]", "analysis": "[analysis]",
           "signals": "[signals.NAME]",
           "initial": "[initial] with 'STATE = value' lines", "simulation": "[simulation] with 'duration = 10.0'"}


def _check_number_given(p, key, value):
    """A string for a numeric parameter (``--set kp=abc``) is reported as not a number, not as out of range."""
    numeric = p.choices is None and not isinstance(p.value, bool | str)
    if numeric and isinstance(value, str):
        raise ScenarioError(f"{key} = {value!r} is not a number: valid is {p.valid}")


def load_scenario(path, overrides: dict | None = None) -> ScenarioSpec:
    """Read and completely validate a scenario file (plus ``--set`` overrides)."""
    path = Path(path)
    data, text = read_toml(path, "scenario file")
    return scenario_from_dict(apply_overrides(data, overrides or {}), source=text, name=path.name, base=path.parent)


def scenario_from_dict(data: dict, source: str = "", name: str = "scenario", base=None) -> ScenarioSpec:
    """Validate the parsed contents of a scenario file (``base``: its folder, for files it names)."""
    check_depth(data, name)
    for key in data:
        if key not in _TOP:
            raise UnknownNameError("top-level key", key, _TOP)
    ps = _parameter_set(data, name, base)
    s = _simulation(data, name)
    signals, units, by_distance, files = _signals(data.get("signals") or {}, base)
    if param_registry.is_file_name(data["params"]):
        files.insert(0, _digest("params", data["params"], base))
    initial = _initial(data.get("initial") or {})
    groups = tuple((tuple(g.components), _group_options(i, g)) for i, g in enumerate(s.groups))
    solver = SolverOptions(s.solver, s.step, s.rtol, s.atol, s.max_steps, groups)
    scenario = Scenario(s.duration, signals, dict(initial), solver, s.log_interval, units=units)
    desc = data.get("description", "")
    return ScenarioSpec(ps, scenario, signals, desc if isinstance(desc, str) else "", source, by_distance,
                        tuple(files))


def _group_options(i: int, g: GroupSection) -> SolverOptions:
    """The solver of ``[[simulation.groups]]`` number ``i``, its range errors naming ``simulation.groups[i]``."""
    try:
        return SolverOptions(g.solver, g.step, g.rtol, g.atol, g.max_steps)
    except ParameterError as e:
        raise ParameterError(e.name.replace("simulation.", f"simulation.groups[{i}].", 1), e.value,
                             e.valid) from None


def _parameter_set(data: dict, name: str, base) -> ParameterSet:
    """The set ``params`` names, with the file's ``[plant]``/``[controller]`` overrides (tables checked)."""
    if "params" not in data:
        raise ScenarioError(f"{name}: needs 'params = \"NAME\"' naming a parameter set "
                            f"({', '.join(param_registry.names())})")
    if not isinstance(data["params"], str):
        raise ParameterError("params", data["params"], "the name of a parameter set or a .toml file")
    ps = param_registry.resolve(data["params"], base)
    for section, example in _TABLES.items():
        if section in data and not isinstance(data[section], dict):
            raise ScenarioError(f"{name}: {section} = {reprlib.repr(data[section])} must be a table, e.g. {example}")
    overrides = {}
    for section in ("plant", "controller", "analysis"):
        for key, value in flatten(data.get(section, {}), section):
            if key not in ps.parameters:
                close = difflib.get_close_matches(key, list(ps.keys()), n=3, cutoff=0.6)
                raise UnknownNameError(f"parameter of set {ps.name!r}", key, close or ps.keys())
            _check_number_given(ps.parameters[key], key, value)
            overrides[key] = value
    return ps.with_overrides(overrides)


def _simulation(data: dict, name: str) -> SimulationSection:
    sim = data.get("simulation")
    if not isinstance(sim, dict):
        raise ScenarioError(f"{name}: needs a [simulation] table with at least 'duration'")
    try:
        return SimulationSection.model_validate(sim)
    except pydantic.ValidationError as e:
        raise _pydantic_error("simulation", e, SimulationSection) from None


def _signals(tables: dict, base):
    """``(signals, units, by_distance, files)`` of the ``[signals.NAME]`` tables: schedules of time (with their
    declared units), the signals given by distance (routes) and the digests of the files they read."""
    signals, units, by_distance, files = {}, {}, {}, []
    for sig_name, body in tables.items():
        if not isinstance(body, dict):
            raise ScenarioError(f"signals.{sig_name} must be a table with a 'kind'")
        if body.get("kind") == "table":  # a column of a CSV/Parquet file (io/table_signal.py)
            from .table_signal import column_unit, table_signal

            signals[sig_name] = table_signal(sig_name, body, base)
            units[sig_name] = column_unit(body["column"])
            files.append(_digest(f"signals.{sig_name}", body["file"], base))
            continue
        if body.get("kind") in ("route", "distance_steps"):  # by distance (io/route_signal.py)
            from .route_signal import route_signal

            by_distance[sig_name] = route_signal(sig_name, body, base)
            if body["kind"] == "route":
                files.append(_digest(f"signals.{sig_name}", body["file"], base))
            continue
        try:
            section = SignalSection.model_validate(body)
            signals[sig_name] = _signal(sig_name, section)
        except pydantic.ValidationError as e:
            raise _pydantic_error(f"signals.{sig_name}", e, SignalSection) from None
        if section.unit is not None:
            units[sig_name] = section.unit
    return signals, units, by_distance, files


def _digest(label: str, name: str, base) -> tuple:
    """``(label, file name, sha256)`` of a file the scenario names (relative to its folder ``base``), read
    after its reader accepted it."""
    path = Path(name)
    path = path if path.is_absolute() else (Path(base) if base is not None else Path.cwd()) / path
    try:
        return label, path.name, hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as e:
        raise ScenarioError(f"{label}: cannot read {path}: {e.strerror or e}") from None


def _initial(initial: dict) -> dict:
    """The ``[initial]`` table, every value a finite number within :data:`SIGNAL_LIMIT`."""
    for k, v in initial.items():
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ScenarioError(f"initial.{k} = {v!r} is not a number")
        if not (math.isfinite(v) and abs(v) <= SIGNAL_LIMIT):
            raise ParameterError(f"initial.{k}", v, f"a finite number with |x| <= {SIGNAL_LIMIT:g}")
    return initial

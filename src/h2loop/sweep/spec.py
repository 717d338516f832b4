"""Sweep files (TOML): a scenario, the parameters to vary, what to keep per design, how to run.

Format::

    scenario = "../scenarios/first_order_pi.toml"   # relative to the sweep file
    description = "PI gains over a grid"
    method = "grid"               # grid (cartesian product) | lhs (Latin hypercube) | random
    samples = 1000                # lhs / random only
    seed = 1                      # lhs / random only
    chunk_size = 128              # designs per vmapped chunk (one task on a cluster)

    [set]                         # overrides of the scenario, as with `h2loop run --set`
    "simulation.log_interval" = 0.5

    [vary."controller.kp"]        # grid: values = [...] or start/stop/num (linear) or log = true
    start = 0.5
    stop = 4.0
    num = 8
    [vary."controller.ki"]        # lhs/random: low/high (and log = true for log-uniform)
    values = [0.1, 0.3, 1.0]

    [keep]
    metrics = ["ISE", "IAE"]      # default: every scalar the system's summary gives
    trajectories = ["output [-]"] # optional decimated trajectories, stored as lists per design
    every = 10                    # keep every 10th logged sample
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from pathlib import Path
from typing import Literal

import pydantic

from ..core.errors import ParameterError, ScenarioError, UnknownNameError
from ..core.tomlfile import read_toml
from ..io.scenario_file import ScenarioSpec, _check_number_given, apply_overrides, flatten, scenario_from_dict

__all__ = ["SweepSpec", "load_sweep", "VaryRange", "Keep", "MAX_DESIGNS"]

MAX_DESIGNS = 1_000_000
"""Most designs in one sweep (a grid's product of axis lengths, or ``samples``): each design's key and row are
held in memory; split a larger study into several sweeps."""

_TOP = ("scenario", "description", "method", "samples", "seed", "chunk_size", "set", "vary", "keep")


class _Strict(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid")


class VaryRange(_Strict):
    """``[vary.KEY]``: a list, a linear/log grid, or a sampling range."""

    values: list | None = None
    start: float | None = None
    stop: float | None = None
    num: int | None = pydantic.Field(None, ge=1, le=1_000_000)
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False


class Keep(_Strict):
    """``[keep]``: metrics and decimated trajectories stored per design."""

    metrics: list[str] | None = None
    trajectories: list[str] = []
    every: int = pydantic.Field(1, ge=1)


class _Head(_Strict):
    scenario: str
    description: str = ""
    method: Literal["grid", "lhs", "random"] = "grid"
    samples: int | None = pydantic.Field(None, ge=1, le=MAX_DESIGNS)
    seed: int = pydantic.Field(0, ge=0, le=2**63 - 1)
    chunk_size: int = pydantic.Field(128, ge=1, le=1_000_000)
    set: dict = {}
    vary: dict[str, VaryRange]
    keep: Keep = Keep()


_TYPE_WORDS = {"dict_type": "must be a table", "model_type": "must be a table", "string_type": "is not a string",
               "list_type": "is not a list",
               "float_type": "is not a number", "int_type": "is not a whole number",
               "float_parsing": "is not a number", "int_parsing": "is not a whole number",
               "int_from_float": "is not a whole number", "bool_type": "is not true or false",
               "bool_parsing": "is not true or false"}


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the base scenario, the varied keys and their ranges, and the run options."""

    path: str
    text: str
    base: ScenarioSpec
    base_data: dict
    method: str
    samples: int | None
    seed: int
    chunk_size: int
    vary: dict
    keep: Keep
    description: str

    @property
    def fingerprint(self) -> str:
        """Hash of the scenario with the sweep's overrides and of the files it reads (route, table and
        parameter-set files, by content): part of every design's key."""
        items = sorted((k, repr(v)) for k, v in flatten(self.base_data))
        files = self.base.files
        if files:  # (a scenario that reads no file keeps the fingerprint it always had)
            items.append(("files", repr(files)))
        return hashlib.sha256(repr(items).encode()).hexdigest()[:16]


def load_sweep(path, overrides: dict | None = None) -> SweepSpec:
    """Read and completely validate a sweep file, the scenario it names, and every varied key's range."""
    path = Path(path)
    data, text = read_toml(path, "sweep file")
    data = _apply_sweep_overrides(data, overrides or {})
    for key in data:
        if key not in _TOP:
            raise UnknownNameError("top-level key of a sweep file", key, _TOP)
    try:
        head = _Head.model_validate(data)
    except pydantic.ValidationError as e:
        err = e.errors()[0]
        loc = ".".join(str(x) for x in err["loc"])
        if err["type"] == "extra_forbidden":
            fields = VaryRange.model_fields if loc.startswith("vary") else (
                Keep.model_fields if loc.startswith("keep") else _Head.model_fields)
            raise UnknownNameError("key", loc, [loc.rsplit(".", 1)[0] + "." + f if "." in loc else f
                                                for f in fields]) from None
        if err["type"] == "missing":
            raise ScenarioError(f"{path.name}: needs '{loc}'") from None
        if err["type"] in _TYPE_WORDS:
            raise ScenarioError(f"{loc} = {err.get('input')!r} {_TYPE_WORDS[err['type']]}") from None
        if err["type"] == "literal_error":
            raise ParameterError(loc, err.get("input"), f"one of {err['ctx']['expected']}") from None
        valid = " and ".join(f"{sym} {err['ctx'][op]}" for op, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"),
                                                                      ("le", "<=")) if op in err.get("ctx", {}))
        raise ParameterError(loc, err.get("input"), valid or err["msg"]) from None
    scen_path = (path.parent / head.scenario).resolve()
    if not scen_path.exists():
        raise ParameterError("scenario", head.scenario, f"an existing scenario file (looked for {scen_path.name} "
                             "next to the sweep file)")
    scen_data, scen_text = read_toml(scen_path, "scenario file")
    base_data = apply_overrides(scen_data, head.set)
    base = scenario_from_dict(base_data, source=scen_text, name=scen_path.name, base=scen_path.parent)
    if not head.vary:
        raise ScenarioError(f"{path.name}: needs at least one [vary.\"KEY\"] table")
    if head.method != "grid" and head.samples is None:
        raise ScenarioError(f"{path.name}: method {head.method!r} needs 'samples'")
    if head.method == "grid" and {"samples", "seed"} & head.model_fields_set:
        raise ScenarioError(f"{path.name}: 'samples' and 'seed' are for method \"lhs\" or \"random\"; a grid's "
                            "designs are the product of its [vary] axes")
    for key, rng in head.vary.items():
        _check_range(base, key, rng, head.method)
    _check_count(head)
    return SweepSpec(str(path), text, base, base_data, head.method, head.samples, head.seed, head.chunk_size,
                     dict(head.vary), head.keep, head.description)


def _apply_sweep_overrides(data: dict, overrides: dict) -> dict:
    """``--set`` of a sweep file: ``vary.KEY.FIELD`` and ``set.KEY`` address the tables whose names are dotted
    parameter keys (``vary."controller.kp".num``); other keys are set as in a scenario file."""
    import copy

    plain = {}
    data = copy.deepcopy(data)
    for key, value in overrides.items():
        head, _, rest = key.partition(".")
        if head == "set" and rest:
            table = data.setdefault("set", {})
            if not isinstance(table, dict):
                raise ScenarioError(f"--set {key}: 'set' is a value, not a table")
            table[rest.replace('"', "")] = value
        elif head == "vary" and rest:
            param, _, field = rest.rpartition(".")
            table = data.setdefault("vary", {})
            if not isinstance(table, dict):
                raise ScenarioError(f"--set {key}: 'vary' is a value, not a table")
            if field not in VaryRange.model_fields and param.replace('"', "") not in table:  # vary.KEY=VALUE
                table[rest.replace('"', "")] = value
                continue
            entry = table.setdefault(param.replace('"', ""), {})
            if not isinstance(entry, dict):
                raise ScenarioError(f"--set {key}: vary.{param} is a value, not a table")
            entry[field] = value
        else:
            plain[key] = value
    return apply_overrides(data, plain)


def _check_range(base: ScenarioSpec, key: str, rng: VaryRange, method: str):
    p = base.params.parameter(key)  # unknown key -> close-match suggestion
    name = f"vary.{key}"
    wrong = ({"low", "high"} if method == "grid" else {"values", "start", "stop", "num"}) & rng.model_fields_set
    if wrong:
        takes = "values, or start, stop, num" if method == "grid" else "low, high"
        raise ScenarioError(f"{name}: method {method!r} does not take {sorted(wrong)}; it takes {takes} "
                            "(and log, integer)")
    for v in (rng.values or []) + [rng.start, rng.stop, rng.low, rng.high]:
        if v is not None:
            _check_number_given(p, key, v)
    if method == "grid":
        if rng.values is not None:
            if not rng.values or any(x is not None for x in (rng.start, rng.stop, rng.num)):
                raise ScenarioError(f"{name}: give either 'values' or 'start', 'stop', 'num'")
            for v in rng.values:
                p.check(v, key)
        else:
            if None in (rng.start, rng.stop, rng.num):
                raise ScenarioError(f"{name}: a grid needs 'values' or 'start', 'stop' and 'num'")
            p.check(rng.start, key)
            p.check(rng.stop, key)
            if rng.log and (rng.start <= 0 or rng.stop <= 0):
                raise ParameterError(f"{name}.start", rng.start, "> 0 for a log grid")
    else:
        if rng.low is None or rng.high is None or not rng.low < rng.high:
            raise ScenarioError(f"{name}: method lhs/random needs 'low' < 'high'")
        p.check(rng.low, key)
        p.check(rng.high, key)
        if rng.log and rng.low <= 0:
            raise ParameterError(f"{name}.low", rng.low, "> 0 for log-uniform sampling")


def _check_count(head):
    """A grid's design count (the product of its axis lengths) within :data:`MAX_DESIGNS`."""
    if head.method != "grid":
        return
    sizes = [len(r.values) if r.values is not None else r.num for r in head.vary.values()]
    n = math.prod(sizes)
    if n > MAX_DESIGNS:
        raise ScenarioError(f"the grid has {n} designs ({' x '.join(map(str, sizes))}); the limit is "
                            f"{MAX_DESIGNS} per sweep: use fewer points, method = \"lhs\", or several sweeps")

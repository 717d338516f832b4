"""Parameter sets: named values with units, valid ranges and sources.

A parameter set is data (a TOML file in :mod:`h2loop.params`), one per paper, as PyBaMM keeps ``Chen2020``.
Keys are dotted paths (``"plant.stack.cells"``) that scenario files and ``--set`` override; every override is
checked against the key list (with a close-match suggestion) and the parameter's range.

File format::

    [set]
    name = "hung2020"
    system = "bicycle"            # the runnable system these parameters build (h2loop.systems)
    description = "..."
    source = "Hung & Lim (2020), Energies 13, 2986"

    ["plant.stack.cells"]
    value = 40
    unit = "-"
    min = 1                       # optional bounds (inclusive unless min_exclusive/max_exclusive)
    max = 1000
    tag = "P"                     # P given, T typical, C calibrated, N numerical
    source = "Table 2"
    description = "number of cells k"
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path

from .errors import ParameterError, ScenarioError, UnknownNameError

__all__ = ["Parameter", "ParameterSet"]

_FIELDS = {"value", "unit", "min", "max", "min_exclusive", "max_exclusive", "choices", "tag", "source",
           "description", "integer"}


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One parameter: its value, unit, valid range and provenance."""

    key: str
    value: object
    unit: str = "-"
    min: float | None = None
    max: float | None = None
    min_exclusive: bool = False
    max_exclusive: bool = False
    choices: tuple | None = None
    integer: bool = False
    tag: str = ""
    source: str = ""
    description: str = ""

    @property
    def valid(self) -> str:
        """The valid range in words, e.g. ``"[1, 1000]"`` or ``"one of 'a', 'b'"``."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if isinstance(self.value, bool):
            return "true or false"
        lo = "-inf" if self.min is None else f"{self.min:g}"
        hi = "inf" if self.max is None else f"{self.max:g}"
        br = ("(" if self.min_exclusive or self.min is None else "[") + lo + ", " + hi
        br += ")" if self.max_exclusive or self.max is None else "]"
        if self.unit not in ("-", ""):
            br += f" {self.unit}"
        return ("an integer in " if self.integer else "") + br

    def check(self, value, name: str | None = None):
        """Return ``value`` converted to this parameter's type, or raise :class:`ParameterError`."""
        name = name or self.key
        if self.choices is not None:
            if value not in self.choices:
                raise ParameterError(name, value, self.valid)
            return value
        if isinstance(self.value, bool):
            if not isinstance(value, bool):
                raise ParameterError(name, value, self.valid)
            return value
        if isinstance(self.value, str):
            if not isinstance(value, str):
                raise ParameterError(name, value, "a string")
            return value
        if isinstance(self.value, list):
            if not isinstance(value, list) or _shape(value) != _shape(self.value):
                raise ParameterError(name, value, f"a list of the shape of {self.value!r}")
            for v in _flat(value):
                self._check_number(v, name, value)
            return value
        return self._check_number(value, name, value)

    def _check_number(self, value, name, shown):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(name, shown, self.valid)
        x = float(value)
        ok = math.isfinite(x)
        if self.min is not None:
            ok &= x > self.min if self.min_exclusive else x >= self.min
        if self.max is not None:
            ok &= x < self.max if self.max_exclusive else x <= self.max
        if self.integer:
            ok &= float(x).is_integer()
        if not ok:
            raise ParameterError(name, shown, self.valid)
        return int(x) if self.integer else x


def _flat(v):
    for x in v:
        if isinstance(x, list):
            yield from _flat(x)
        else:
            yield x


def _shape(v):
    if not isinstance(v, list):
        return ()
    return (len(v),) + (_shape(v[0]) if v else ())


@dataclasses.dataclass(frozen=True)
class ParameterSet:
    """A named, sourced collection of :class:`Parameter` keyed by dotted path."""

    name: str
    system: str
    parameters: Mapping[str, Parameter]
    description: str = ""
    source: str = ""
    path: str = ""

    @classmethod
    def from_toml(cls, path) -> ParameterSet:
        """Read a parameter-set file (format in the module docstring)."""
        from .tomlfile import read_toml

        path = Path(path)
        data = read_toml(path, "parameter set")[0]
        head = data.pop("set", None)
        if not isinstance(head, dict) or "name" not in head or "system" not in head:
            raise ScenarioError(f"{path.name}: needs a [set] table with 'name' and 'system'")
        params = {}
        for key, spec in data.items():
            if not isinstance(spec, dict) or "value" not in spec:
                raise ScenarioError(f"{path.name}: [{key!r}] needs a 'value'")
            extra = set(spec) - _FIELDS
            if extra:
                raise ScenarioError(f"{path.name}: [{key!r}] has unknown fields {sorted(extra)}")
            if "choices" in spec:
                spec = {**spec, "choices": tuple(spec["choices"])}
            p = Parameter(key=key, **spec)
            p.check(p.value)  # a set must satisfy its own ranges
            params[key] = p
        return cls(head["name"], head["system"], params, head.get("description", ""),
                   head.get("source", ""), str(path))

    # -- access -------------------------------------------------------------------------------------------
    def __getitem__(self, key: str):
        """The value of ``key``."""
        return self.parameter(key).value

    def parameter(self, key: str) -> Parameter:
        """The :class:`Parameter` of ``key``, or an error suggesting close keys."""
        try:
            return self.parameters[key]
        except KeyError:
            raise UnknownNameError(f"parameter of set {self.name!r}", key, self.parameters) from None

    def keys(self):
        """All keys in file order."""
        return self.parameters.keys()

    def values(self, prefix: str = "") -> dict:
        """Values as a flat dict ``{key: value}``, optionally only the keys under ``prefix``."""
        return {k: p.value for k, p in self.parameters.items() if k.startswith(prefix)}

    def get(self, key: str, default=None):
        """The value of ``key``, or ``default`` when the set has no such key."""
        p = self.parameters.get(key)
        return default if p is None else p.value

    def with_overrides(self, overrides: Mapping[str, object]) -> ParameterSet:
        """A copy with ``overrides`` applied, each key and value validated."""
        new = dict(self.parameters)
        for key, value in overrides.items():
            p = self.parameter(key)
            new[key] = dataclasses.replace(p, value=p.check(value, key), tag="user", source="override")
        return dataclasses.replace(self, parameters=new)

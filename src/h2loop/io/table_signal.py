"""Signals from data files: ``kind = "table"`` reads a column of a CSV or Parquet file as a schedule.

Scenario form::

    [signals.grade]
    kind = "table"
    file = "measured/grade.csv"      # relative to the scenario file; .csv or .parquet
    column = "grade [-]"             # the exact column label, with its unit in brackets
    time_column = "time [s]"         # default
    interpolation = "linear"         # linear | hold (zero-order hold: value i from time i on)

The time column must be finite and strictly increasing; the values finite. The unit in the column label is
checked against the ``unit`` key when given (``unit = "-"``). Linear interpolation holds the end values
outside the table (:class:`~h2loop.core.signal.PiecewiseLinear`); hold is
:class:`~h2loop.core.signal.Steps`.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..core.errors import ScenarioError
from ..core.signal import PiecewiseLinear, Steps

__all__ = ["table_signal", "read_table", "FIELDS"]

FIELDS = ("kind", "file", "column", "time_column", "interpolation", "unit")
_UNIT = re.compile(r"\[([^\]]*)\]\s*$")


def read_table(path: Path, columns) -> dict:
    """The named columns of a CSV or Parquet file as float arrays; errors name the file and the column."""
    import pandas as pd

    try:
        if path.suffix.lower() == ".parquet":
            df = pd.read_parquet(path)
        elif path.suffix.lower() == ".csv":
            df = pd.read_csv(path, comment="#")
        else:
            raise ScenarioError(f"table file {path.name}: unknown format {path.suffix!r} (use .csv or .parquet)")
    except (OSError, ValueError, ImportError) as e:
        raise ScenarioError(f"cannot read table file {path}: {e}") from None
    out = {}
    for c in columns:
        if c not in df.columns:
            raise ScenarioError(f"table file {path.name}: no column {c!r}; it has {list(df.columns)}")
        try:
            a = np.asarray(df[c], dtype=float)
        except (TypeError, ValueError):
            raise ScenarioError(f"table file {path.name}: column {c!r} is not numeric") from None
        if not np.all(np.isfinite(a)):
            raise ScenarioError(f"table file {path.name}: column {c!r} has a missing or non-finite value at row "
                                f"{int(np.argmin(np.isfinite(a)))}")
        out[c] = a
    return out


def table_signal(name: str, body: dict, base: Path | None):
    """The signal of a ``kind = "table"`` section (module docstring); ``base`` = the scenario file's folder."""
    extra = sorted(set(body) - set(FIELDS))
    if extra:
        raise ScenarioError(f"signals.{name}: kind 'table' does not take {extra}; it takes "
                            + ", ".join(FIELDS[1:]))
    for key in ("file", "column"):
        if not isinstance(body.get(key), str):
            raise ScenarioError(f"signals.{name}: kind 'table' needs '{key}' (a string)")
    interp = body.get("interpolation", "linear")
    if interp not in ("linear", "hold"):
        raise ScenarioError(f"signals.{name}.interpolation = {interp!r}: valid is 'linear' or 'hold'")
    column, time_col = body["column"], body.get("time_column", "time [s]")
    if not isinstance(time_col, str) or _UNIT.search(time_col) is None or _UNIT.search(time_col)[1] != "s":
        raise ScenarioError(f"signals.{name}.time_column = {time_col!r}: valid is a label in seconds, 'time [s]'")
    unit = _UNIT.search(column)
    if unit is None:
        raise ScenarioError(f"signals.{name}.column = {column!r}: the label needs its unit, e.g. 'grade [-]'")
    if "unit" in body and body["unit"] != unit[1]:
        raise ScenarioError(f"signals.{name}: column {column!r} is in [{unit[1]}], the signal needs "
                            f"[{body['unit']}]")
    path = Path(body["file"])
    if not path.is_absolute():
        path = (base or Path.cwd()) / path
    cols = read_table(path, (time_col, column))
    t, v = cols[time_col], cols[column]
    if t.size == 0 or np.any(np.diff(t) <= 0):
        raise ScenarioError(f"table file {path.name}: column {time_col!r} must be non-empty and strictly "
                            "increasing")
    return (PiecewiseLinear if interp == "linear" else Steps)(t, v)

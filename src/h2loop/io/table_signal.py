"""Signals from data files: ``kind = "table"`` reads a column of a CSV or Parquet file as a schedule.

Scenario form::

    [signals.grade]
    kind = "table"
    file = "measured/grade.csv"      # relative to the scenario file; .csv or .parquet
    column = "grade [-]"             # the exact column label, with its unit in brackets
    time_column = "time [s]"         # default
    interpolation = "linear"         # linear | hold (zero-order hold: value i from time i on)

The time column must be finite and strictly increasing; the values finite, of magnitude at most 1e12, in a
file of at most :data:`MAX_TABLE_BYTES`. The unit in the column label is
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

__all__ = ["column_unit", "table_signal", "read_table", "FIELDS"]

FIELDS = ("kind", "file", "column", "time_column", "interpolation", "unit")
MAX_TABLE_BYTES = 256 * 2**20
"""Largest table file read (256 MiB, some ten million rows of a CSV): the whole file is held in memory."""
_UNIT = re.compile(r"\[([^\]]*)\]\s*$")



def column_unit(column: str) -> str:
    """The unit in a column label (``"grade [-]"`` → ``"-"``); ``table_signal`` has checked it is there."""
    return _UNIT.search(column)[1]

def read_table(path: Path, columns) -> dict:
    """The named columns of a CSV or Parquet file as float arrays; errors name the file and the column."""
    import pandas as pd

    from .scenario_file import SIGNAL_LIMIT

    try:
        size = path.stat().st_size
    except OSError as e:
        raise ScenarioError(f"cannot read table file {path}: {e.strerror or e}") from None
    if not path.is_file():
        raise ScenarioError(f"table file {str(path)!r} is not a regular file (a folder, device or pipe)")
    if size > MAX_TABLE_BYTES:
        raise ScenarioError(f"table file {path.name} is too large ({size} bytes): the limit is "
                            f"{MAX_TABLE_BYTES // 2**20} MiB ({MAX_TABLE_BYTES} bytes)")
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
        big = np.abs(a) > SIGNAL_LIMIT
        if np.any(big):
            i = int(np.argmax(big))
            raise ScenarioError(f"table file {path.name}: column {c!r} = {a[i]:g} at row {i} is out of range: valid "
                                f"is a finite number with |x| <= {SIGNAL_LIMIT:g}")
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

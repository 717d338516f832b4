"""Published numbers as data, and their comparison with what a study computes.

Each study keeps its paper's numbers in ``studies/data/<study>_published.toml``, one table per number::

    [power_k40]
    quantity = "stack power, k = 40"
    value = 339.3
    unit = "W"
    source = "Section 3.2, Fig. 4"
    case = "cells"                        # the study's case it compares with
    metric = "stack power [W], k = 40"    # the value of that case it compares with
    cause = "inconsistent"                # optional: why it may not be reproduced (comparison.CAUSES)
    comment = "..."                       # optional: h2loop's note on the row (else the paper's ``note``)

A study computes a :data:`Values` mapping ``(case, metric) -> float | Computed | NotComputed``;
:func:`compare` pairs every published number with its value. A number whose value is missing or
:class:`NotComputed` keeps its row, with "not computed: <reason>" as its note: no published number is dropped.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Mapping
from pathlib import Path

from ..core.errors import H2loopError
from .comparison import Row

__all__ = ["Published", "Computed", "NotComputed", "Values", "load_published", "compare"]

_DATA = Path(__file__).parent / "data"
_FIELDS = ("quantity", "value", "unit", "source", "case", "metric")


@dataclasses.dataclass(frozen=True)
class Published:
    """One published number and the computed value it compares with (``case``, ``metric``)."""

    key: str
    quantity: str
    value: float
    unit: str
    source: str
    case: str
    metric: str
    note: str = ""
    """How the paper states it."""
    comment: str = ""
    """h2loop's note on the comparison (shown instead of ``note`` when given)."""
    cause: str = ""
    """Why it may not be reproduced: a key of :data:`h2loop.studies.comparison.CAUSES` or of the study's own."""


@dataclasses.dataclass(frozen=True)
class NotComputed:
    """A value the study does not compute, and why (shown in the row's note)."""

    reason: str
    cause: str = ""
    """Overrides the published number's cause (e.g. "not run" for a design left out of the reduced run)."""


@dataclasses.dataclass(frozen=True)
class Computed:
    """A computed value with a note that depends on the run (shown instead of the published number's)."""

    value: float
    note: str


Values = Mapping[tuple[str, str], "float | Computed | NotComputed | None"]
"""What a study computed: ``(case, metric) -> value``; None or :class:`NotComputed` when it has no value."""


def load_published(study: str, path: Path | None = None) -> tuple[Published, ...]:
    """The published numbers of ``study`` (``studies/data/<study>_published.toml``, or ``path``)."""
    path = path or _DATA / f"{study}_published.toml"
    data = tomllib.loads(path.read_text())
    out = []
    for key, entry in data.items():
        missing = [f for f in _FIELDS if f not in entry]
        if missing:
            raise H2loopError(f"{path.name}: [{key}] lacks {', '.join(missing)} (every published number names "
                              f"its {', '.join(_FIELDS)})")
        out.append(Published(key, entry["quantity"], float(entry["value"]), entry["unit"], entry["source"],
                             entry["case"], entry["metric"], entry.get("note", ""), entry.get("comment", ""),
                             entry.get("cause", "")))
    return tuple(out)


def _value(v) -> float | None:
    if v is None or isinstance(v, NotComputed):
        return None
    return float(v.value if isinstance(v, Computed) else v)


def compare(published, values: Values, extra: Mapping[str, Values] | None = None) -> list[Row]:
    """One :class:`~h2loop.studies.comparison.Row` per published number, in the order given.

    ``extra``: further columns (title → values of the same cases and metrics, e.g. the study run with another
    parameter set), shown beside h2loop's value.
    """
    rows = []
    for p in published:
        v = values.get((p.case, p.metric))
        note, cause = p.comment or p.note, p.cause
        if isinstance(v, Computed):
            note = v.note or note
        if v is None or isinstance(v, NotComputed):
            why = v.reason if isinstance(v, NotComputed) else f"no value {p.metric!r} of case {p.case!r}"
            note = f"not computed: {why}" + (f"; {note}" if note else "")
            cause = v.cause or cause if isinstance(v, NotComputed) else cause
        cols = tuple((title, _value(vals.get((p.case, p.metric)))) for title, vals in (extra or {}).items())
        rows.append(Row(p.quantity, p.unit, p.value, _value(v), p.source, note, cause, cols))
    return rows

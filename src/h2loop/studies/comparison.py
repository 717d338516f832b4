"""Published-versus-reproduced tables, shared by every study.

Published numbers are data: each study keeps them in ``studies/data/<study>_published.toml`` with the table,
figure or section they come from and the case and metric they compare with (:mod:`.published` reads them and
pairs each with its computed value). ``comparison.csv`` has the columns
``quantity, unit, published, reproduced, rel_error, source, note`` (full precision, for machines); the
tables people read (:func:`markdown_table`, the HTML page) show 4 significant digits (:func:`fmt_number`) and
:func:`summary` says in one paragraph how many published numbers are reproduced within 5 % and 20 % and why
the others are not, by the cause each study gives its rows (:data:`CAUSES`).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from pathlib import Path

from ..io.atomic import write_text

__all__ = ["Row", "write_comparison", "markdown_table", "table_cells", "extra_titles", "COLUMNS",
           "CAUSES", "fmt_number",
           "fmt_percent", "fmt_change", "summary"]

COLUMNS = ("quantity", "unit", "published", "reproduced", "rel_error", "source", "note")
CAUSES = {
    "reduced": "the reduced run (--quick) is not the paper's scenario",
    "inconsistent": "the published number contradicts the paper's own data (see the physical-consistency "
                    "findings)",
    "model": "the model differs from the paper's hardware or model in a documented way",
    "unreachable": "the published target is not reachable on this model within the actuator limits",
    "tuning": "the gains are tuned on this model, whose dynamics differ from the paper's",
    "not run": "not run in the reduced mode",
    "definition": "",
}
"""Why a published number is not reproduced: the categories :func:`summary` counts (``Row.cause``);
"definition" marks a row that holds by definition (a baseline's 100 % of itself), left out of the counts."""


@dataclasses.dataclass(frozen=True)
class Row:
    """One published quantity next to h2loop's value."""

    quantity: str
    unit: str
    published: float | None
    reproduced: float | None
    source: str
    note: str = ""
    cause: str = ""
    """Why the row may not reproduce the published number: a key of :data:`CAUSES` or of the study's own
    causes given to :func:`summary` (empty: no known reason)."""
    extra: tuple[tuple[str, float | None], ...] = ()
    """Further values beside h2loop's, ``(column title, value)`` (e.g. the study run with another parameter
    set); the tables and ``comparison.csv`` gain one column per title after the standard ones."""

    @property
    def rel_error(self) -> float | None:
        """``(reproduced - published) / |published|``, or None when either is missing or published is 0."""
        if self.published is None or self.reproduced is None or self.published == 0:
            return None
        if not (math.isfinite(self.published) and math.isfinite(self.reproduced)):
            return None
        return (self.reproduced - self.published) / abs(self.published)


def write_comparison(path, rows) -> Path:
    """Write ``comparison.csv`` atomically."""
    buf = io.StringIO()
    w = csv.writer(buf)
    rows = list(rows)
    titles = extra_titles(rows)
    w.writerow(COLUMNS + titles)
    for r in rows:
        rel = r.rel_error
        extra = dict(r.extra)
        w.writerow([r.quantity, r.unit, _num(r.published), _num(r.reproduced),
                    "" if rel is None else f"{rel:.10g}", r.source, r.note, *(_num(extra.get(t)) for t in titles)])
    return write_text(path, buf.getvalue())


def extra_titles(rows) -> tuple[str, ...]:
    """The titles of the rows' extra columns (:attr:`Row.extra`), in order of first appearance."""
    return tuple(dict.fromkeys(t for r in rows for t, _ in r.extra))


def table_cells(rows) -> tuple[tuple[str, ...], list[tuple[str, ...]]]:
    """``(header, cells)`` of the comparison table people read (4 significant digits, relative error in %),
    the one source of its Markdown and HTML forms."""
    rows = list(rows)
    titles = extra_titles(rows)
    header = ("quantity", "unit", "published", "reproduced", "rel. error", *titles, "source", "note")
    cells = []
    for r in rows:
        extra = dict(r.extra)
        cells.append((r.quantity, r.unit, fmt_number(r.published, 6), fmt_number(r.reproduced),
                      fmt_percent(r.rel_error), *(fmt_number(extra.get(t)) for t in titles), r.source, r.note))
    return header, cells


def markdown_table(rows) -> str:
    """The rows as a Markdown table (:func:`table_cells`)."""
    header, cells = table_cells(rows)
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(c) + " |" for c in cells]
    return "\n".join(out) + "\n"


def fmt_number(v, digits: int = 4) -> str:
    """``v`` for a reader: ``digits`` significant digits, no trailing zeros, exponent only below 1e-3 or from
    1e6 (``6.39e-3``, ``3.1e6``); ``""`` for None and ``"–"`` for NaN or an infinity (no raw ``nan``)."""
    if v is None:
        return ""
    v = float(v)
    if not math.isfinite(v):
        return "–"
    if v == 0:
        return "0"
    a = abs(v)
    if a < 1e-3 or a >= 1e6:
        mant, exp = f"{v:.{digits - 1}e}".split("e")
        mant = mant.rstrip("0").rstrip(".") if "." in mant else mant
        return f"{mant}e{int(exp)}"
    decimals = digits - 1 - math.floor(math.log10(a))
    if decimals < 0:  # 38297 -> 38300: the digits beyond the significant ones are zeros
        return f"{round(v, decimals):.0f}"
    s = f"{v:.{decimals}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def fmt_percent(rel) -> str:
    """A relative error as a signed percentage with one decimal (``+5.6 %``; ``0.0 %``, never ``-0.0 %``)."""
    if rel is None or not math.isfinite(rel):
        return ""
    p = 100.0 * rel
    if abs(p) < 0.05:
        return "0.0 %"
    return f"{p:+.0f} %" if abs(p) >= 1000 else f"{p:+.1f} %"


def fmt_change(v, decimals: int = 1, unit: str = " %") -> str:
    """A signed change already in ``unit`` (``+10.4 %``); zero shows unsigned (``0.0 %``), NaN as ``–``."""
    if v is None or not math.isfinite(v):
        return "–"
    s = f"{v:+.{decimals}f}"
    return (f"{0:.{decimals}f}" if float(s) == 0 else s) + unit


def summary(rows, quick: bool = False, causes: dict | None = None) -> str:
    """One paragraph: how many published numbers are within 5 % and within 20 %, and the causes of the rest.

    ``causes`` adds the study's own categories to :data:`CAUSES` (key: the reason, read after "because").
    In ``quick`` mode every row beyond 20 % counts as "reduced" (the scenario is not the paper's), except those
    not run at all.
    """
    rows, causes = list(rows), {**CAUSES, **(causes or {})}
    rated = [r for r in rows if r.published is not None and r.cause != "definition"]
    trivial = sum(1 for r in rows if r.cause == "definition")
    rel = [r.rel_error for r in rated]
    n5 = sum(1 for e in rel if e is not None and abs(e) < 0.05)
    n20 = sum(1 for e in rel if e is not None and abs(e) < 0.20)
    rest = [r for r, e in zip(rated, rel, strict=True) if e is None or abs(e) >= 0.20]
    text = (f"Of {len(rated)} published numbers, {n5} are reproduced within 5 % and {n20} within 20 %"
            + ("" if not rest else f"; the other {len(rest)}: "))
    if rest:
        by: dict[str, int] = {}
        for r in rest:
            key = "reduced" if quick and r.cause != "not run" else r.cause
            by[key] = by.get(key, 0) + 1
        parts = [f"{n} because {causes[k]}" for k, n in sorted(by.items(), key=lambda kv: -kv[1]) if k]
        if by.get(""):
            parts.append(f"{by['']} not yet explained")
        text += "; ".join(parts)
    if trivial:
        text += f". {trivial} rows hold by definition (a baseline in % of itself) and are not counted"
    extra = len(rows) - len(rated) - trivial
    if extra:
        text += f". {extra} further rows are h2loop's own values with no published number"
    return text + "."


def _num(v):
    if v is None:
        return ""
    return f"{v:.10g}"

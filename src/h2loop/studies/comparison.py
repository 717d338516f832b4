"""Published-versus-reproduced tables, shared by every study.

Published numbers are data: each study keeps them in ``studies/data/<study>_published.toml`` with the table,
figure or section they come from, and :func:`load_published` reads them. ``comparison.csv`` has the columns
``quantity, unit, published, reproduced, rel_error, source, note``.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import tomllib
from pathlib import Path

from ..io.atomic import write_text

__all__ = ["Row", "load_published", "write_comparison", "markdown_table", "COLUMNS"]

COLUMNS = ("quantity", "unit", "published", "reproduced", "rel_error", "source", "note")
_DATA = Path(__file__).parent / "data"


@dataclasses.dataclass(frozen=True)
class Row:
    """One published quantity next to h2loop's value."""

    quantity: str
    unit: str
    published: float | None
    reproduced: float | None
    source: str
    note: str = ""

    @property
    def rel_error(self) -> float | None:
        """``(reproduced - published) / |published|``, or None when either is missing or published is 0."""
        if self.published is None or self.reproduced is None or self.published == 0:
            return None
        if not (math.isfinite(self.published) and math.isfinite(self.reproduced)):
            return None
        return (self.reproduced - self.published) / abs(self.published)


def load_published(study: str) -> dict:
    """The published numbers of ``study``: ``{key: {"value", "unit", "source", ...}}``."""
    path = _DATA / f"{study}_published.toml"
    return tomllib.loads(path.read_text())


def write_comparison(path, rows) -> Path:
    """Write ``comparison.csv`` atomically."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(COLUMNS)
    for r in rows:
        rel = r.rel_error
        w.writerow([r.quantity, r.unit, _num(r.published), _num(r.reproduced),
                    "" if rel is None else f"{rel:.10g}", r.source, r.note])
    return write_text(path, buf.getvalue())


def markdown_table(rows) -> str:
    """The rows as a Markdown table (relative error in %)."""
    out = ["| quantity | unit | published | reproduced | rel. error | source | note |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        rel = r.rel_error
        out.append(f"| {r.quantity} | {r.unit} | {_num(r.published)} | {_num(r.reproduced)} | "
                   f"{'' if rel is None else f'{100 * rel:+.1f} %'} | {r.source} | {r.note} |")
    return "\n".join(out) + "\n"


def _num(v):
    if v is None:
        return ""
    return f"{v:.10g}"

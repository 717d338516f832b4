"""The main job's report: ``DIR/index.html``, one self-contained page for all studies.

Per study: a one-paragraph summary (how many published numbers are reproduced within 5 % and 20 %, and why the
others are not), the published-versus-reproduced table coloured by deviation (4 significant digits), every
figure the study declares with its caption (embedded as base64 PNG, so the page needs no network and no other
file; a missing one is marked), the study's own report and the run's settings (h2loop version, parameter
sets, solver, wall time).

Everything comes from the :class:`~.base.StudyResult` each study's ``reproduce`` returns: its rows, its
:class:`~.report.Report` (rendered by :func:`~.report.to_html`, the same model ``report.md`` is written from,
so nothing is read back from ``report.md``), its causes of deviation and settings.
"""

from __future__ import annotations

import base64
import html
import platform
from pathlib import Path

from .. import __version__
from ..io.atomic import write_text
from .base import StudyResult
from .comparison import summary, table_cells
from .report import to_html

__all__ = ["write_index", "deviation_class"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{border-bottom:2px solid #2a6;padding-bottom:.2em} h2{margin-top:2.2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:1em 0;font-size:.88em} th,td{border:1px solid #ccc;padding:.25em .5em}
th{background:#f0f3f5} td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.ok td.dev{background:#d7f2dc} tr.near td.dev{background:#fbf0c4} tr.far td.dev{background:#f7d0cc}
tr.na td.dev{background:#eee}
figure{margin:1.2em 0} figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.88em;color:#444;max-width:900px} p.summary{background:#f6f8fa;padding:.6em .8em;
border-left:4px solid #2a6} .missing{color:#b00;font-weight:bold}
.legend span{display:inline-block;padding:0 .5em;margin-right:.5em} code{background:#f4f4f4;padding:0 .2em}
nav a{margin-right:1em} .settings td{font-size:.85em}
"""


def deviation_class(rel) -> str:
    """CSS class of a relative error: ok (< 5 %), near (< 20 %), far, or na (no number)."""
    if rel is None:
        return "na"
    a = abs(rel)
    return "ok" if a < 0.05 else "near" if a < 0.20 else "far"


def _img(path: Path, alt: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return (f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}" '
            f'data-file="{html.escape(path.name)}">')


def _comparison_html(rows) -> str:
    rows = list(rows)
    header, cells = table_cells(rows)
    n_extra = len(header) - 7
    kinds = ("", "", "num", "num", "num dev", *(["num"] * n_extra), "", "")
    head = "".join(f"<th>{'deviation' if h == 'rel. error' else html.escape(h)}</th>" for h in header)
    out = [f'<table class="comparison"><thead><tr>{head}</tr></thead><tbody>']
    for r, row in zip(rows, cells, strict=True):
        cls = "na" if r.cause == "definition" else deviation_class(r.rel_error)  # a baseline's 100 % of itself
        tds = "".join(f'<td class="{k}">{html.escape(c)}</td>' if k else f"<td>{html.escape(c)}</td>"
                      for k, c in zip(kinds, row, strict=True))
        out.append(f'<tr class="{cls}">{tds}</tr>')
    out.append("</tbody></table>")
    return "".join(out)


def _figures_html(d: Path, captions: dict) -> str:
    parts = []
    for name, caption in captions.items():
        p = d / name
        img = _img(p, caption) if p.is_file() else f'<p class="missing">missing figure {html.escape(name)}</p>'
        parts.append(f"<figure>{img}<figcaption>{html.escape(caption)}</figcaption></figure>")
    return "\n".join(parts)


def _settings_html(settings, wall_s=None) -> str:
    settings = dict(settings)
    if wall_s is not None:
        settings["wall time [s]"] = f"{wall_s:.1f}"
    if not settings:
        return ""
    return ('<h3>Settings of this run</h3><table class="settings"><tbody>' + "".join(
        f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(str(v))}</td></tr>" for k, v in settings.items())
        + "</tbody></table>")


def _study_section(name: str, res: StudyResult) -> str:
    """A study's section from its report model: summary, coloured table, figures, report text, settings."""
    parts = [f'<section id="{name}"><h2>{html.escape(res.title)}</h2>']
    if res.rows:
        text = summary(res.rows, res.quick, res.causes)
        parts.append(f'<p class="summary">{html.escape(text)}</p>')
        parts.append("<h3>Published versus reproduced</h3>" + _comparison_html(res.rows))
    if res.report.figures:
        parts.append("<h3>Figures</h3>" + _figures_html(res.folder, res.captions))
    body = to_html(res.report, level=4)
    if body:
        parts.append("<h3>Report</h3>" + body)
    parts.append(_settings_html(res.settings, res.wall_s))
    parts.append("</section>")
    return "\n".join(parts)


def write_index(out, results: dict, wall: float | None = None) -> Path:
    """Write ``out/index.html`` for the studies in ``results`` (name → the :class:`~.base.StudyResult` its
    ``reproduce`` returned)."""
    out = Path(out)
    nav = "".join(f'<a href="#{n}">{html.escape(r.title)}</a>' for n, r in results.items())
    head = (f"<p>h2loop {__version__} · Python {platform.python_version()} · "
            + (f"whole job {wall:.0f} s · " if wall is not None else "")
            + f"{len(results)} studies</p>"
            '<p class="legend">deviation from the published number: '
            '<span style="background:#d7f2dc">&lt; 5 %</span><span style="background:#fbf0c4">&lt; 20 %</span>'
            '<span style="background:#f7d0cc">≥ 20 %</span><span style="background:#eee">no number</span></p>')
    body = "\n".join(_study_section(n, r) for n, r in results.items())
    page = (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>h2loop: the studies</title>'
            f"<style>{_CSS}</style></head><body><h1>h2loop: the seed studies reproduced and the hybrid study</h1>{head}"
            f"<nav>{nav}</nav>{body}</body></html>\n")
    return write_text(out / "index.html", page)

"""The main job's report: ``DIR/index.html``, one self-contained page for all studies.

Per study: the published-versus-reproduced table coloured by deviation, the regenerated figures (embedded as
base64 PNG, so the page needs no network and no other file), the study's own report (with its
physical-consistency findings) and the run's settings (h2loop version, parameter sets, solver, wall time).
"""

from __future__ import annotations

import base64
import csv
import html
import platform
import re
from pathlib import Path

from .. import __version__
from ..io.atomic import write_text
from ..io.markdown import markdown_to_html

__all__ = ["write_index", "deviation_class"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{border-bottom:2px solid #2a6;padding-bottom:.2em} h2{margin-top:2.2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:1em 0;font-size:.88em} th,td{border:1px solid #ccc;padding:.25em .5em}
th{background:#f0f3f5} td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.ok td.dev{background:#d7f2dc} tr.near td.dev{background:#fbf0c4} tr.far td.dev{background:#f7d0cc}
tr.na td.dev{background:#eee}
figure{margin:1em 0} figure img{max-width:100%;border:1px solid #ddd} figcaption{font-size:.85em;color:#555}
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
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'


def _comparison_html(path: Path) -> str:
    with path.open() as f:
        rows = list(csv.DictReader(f))
    out = ['<table class="comparison"><thead><tr><th>quantity</th><th>unit</th><th>published</th>'
           '<th>reproduced</th><th>deviation</th><th>source</th><th>note</th></tr></thead><tbody>']
    for r in rows:
        rel = float(r["rel_error"]) if r.get("rel_error") else None
        dev = "" if rel is None else f"{100 * rel:+.1f} %"
        out.append(f'<tr class="{deviation_class(rel)}"><td>{html.escape(r["quantity"])}</td>'
                   f'<td>{html.escape(r["unit"])}</td><td class="num">{html.escape(r["published"])}</td>'
                   f'<td class="num">{html.escape(r["reproduced"])}</td><td class="num dev">{dev}</td>'
                   f'<td>{html.escape(r["source"])}</td><td>{html.escape(r["note"])}</td></tr>')
    out.append("</tbody></table>")
    return "".join(out)


def _study_section(out: Path, name: str, result: dict) -> str:
    d = out / name
    parts = [f'<section id="{name}"><h2>{html.escape(result.get("title", name))}</h2>']
    comp = d / "comparison.csv"
    if comp.is_file():
        parts.append("<h3>Published versus reproduced</h3>" + _comparison_html(comp))
    settings = dict(result.get("settings", {}))
    if "wall_s" in result:
        settings["wall time [s]"] = f"{result['wall_s']:.1f}"
    if settings:
        parts.append('<h3>Settings of this run</h3><table class="settings"><tbody>' + "".join(
            f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(str(v))}</td></tr>" for k, v in settings.items())
            + "</tbody></table>")
    report = d / "report.md"
    if report.is_file():
        def image(src, alt):
            p = d / src
            return _img(p, alt) if p.is_file() else f"<em>missing figure {html.escape(src)}</em>"

        parts.append("<h3>Report</h3>" + markdown_to_html(_without_duplicates(report.read_text()), image=image,
                                                           shift=2))
    parts.append("</section>")
    return "\n".join(parts)


def _without_duplicates(md: str) -> str:
    """The report without its title and its published-versus-reproduced table (the page shows both)."""
    md = re.sub(r"\A# .*\n", "", md)
    return re.sub(r"^## Published (versus|against) reproduced.*?(?=^## |\Z)", "", md, flags=re.S | re.M)


def write_index(out, results: dict, wall: float | None = None) -> Path:
    """Write ``out/index.html`` for the studies in ``results`` (name → the dict ``reproduce`` returned)."""
    out = Path(out)
    nav = "".join(f'<a href="#{n}">{html.escape(r.get("title", n))}</a>' for n, r in results.items())
    head = (f"<p>h2loop {__version__} · Python {platform.python_version()} · "
            + (f"whole job {wall:.0f} s · " if wall is not None else "")
            + f"{len(results)} studies</p>"
            '<p class="legend">deviation from the published number: '
            '<span style="background:#d7f2dc">&lt; 5 %</span><span style="background:#fbf0c4">&lt; 20 %</span>'
            '<span style="background:#f7d0cc">≥ 20 %</span><span style="background:#eee">no number</span></p>')
    body = "\n".join(_study_section(out, n, r) for n, r in results.items())
    page = (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>h2loop: the three studies</title>'
            f"<style>{_CSS}</style></head><body><h1>h2loop: the seed studies reproduced</h1>{head}"
            f"<nav>{nav}</nav>{body}</body></html>\n")
    return write_text(out / "index.html", page)

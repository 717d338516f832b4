"""A study's report as data, rendered to ``report.md`` and to its section of the HTML page from one source.

A :class:`Report` holds the study's title, an introduction, the published-versus-reproduced rows
(:class:`~h2loop.studies.comparison.Row`), the study's own sections (paragraphs of Markdown inline text and
tables) and its figures with their captions. :func:`to_markdown` writes ``report.md``;
:func:`to_html` renders the same report for the page, which shows the comparison table and the figures itself
(coloured, embedded), so nothing is read back from ``report.md``. Inline text (``**bold**``, ``*em*``,
```code```) is rendered by markdown-it-py (:func:`h2loop.io.markdown.markdown_to_html`).
"""

from __future__ import annotations

import dataclasses
import html
from collections.abc import Callable

from .comparison import Row, markdown_table

__all__ = ["Paragraph", "Table", "Section", "Figure", "Report", "to_markdown", "to_html", "inline_html"]


@dataclasses.dataclass(frozen=True)
class Paragraph:
    """A paragraph of Markdown inline text."""

    text: str


@dataclasses.dataclass(frozen=True)
class Table:
    """A table of text cells (inline Markdown allowed)."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


Block = Paragraph | Table


@dataclasses.dataclass(frozen=True)
class Section:
    """A titled section of the report."""

    title: str
    blocks: tuple[Block, ...]


@dataclasses.dataclass(frozen=True)
class Figure:
    """A figure the study wrote: its file name (in the study's folder) and its caption."""

    file: str
    caption: str


@dataclasses.dataclass(frozen=True)
class Report:
    """Everything a study's report says.

    ``comparison_notes`` are paragraphs placed under the published-versus-reproduced table (how to read it);
    ``sections`` follow it, then the figures.
    """

    title: str
    intro: tuple[Block, ...] = ()
    rows: tuple[Row, ...] = ()
    comparison_notes: tuple[Block, ...] = ()
    sections: tuple[Section, ...] = ()
    figures: tuple[Figure, ...] = ()
    comparison_title: str = "Published versus reproduced"


def _block_md(block: Block) -> str:
    if isinstance(block, Paragraph):
        return block.text + "\n"
    lines = ["| " + " | ".join(block.header) + " |", "|" + "---|" * len(block.header)]
    lines += ["| " + " | ".join(r) + " |" for r in block.rows]
    return "\n".join(lines) + "\n"


def to_markdown(report: Report) -> str:
    """``report.md``: title, introduction, the comparison table and its notes, the sections, the figures."""
    parts = [f"# {report.title}\n"]
    parts += [_block_md(b) for b in report.intro]
    if report.rows or report.comparison_notes:
        parts.append(f"## {report.comparison_title}\n")
        if report.rows:
            parts.append(markdown_table(report.rows))
        parts += [_block_md(b) for b in report.comparison_notes]
    for s in report.sections:
        parts.append(f"## {s.title}\n")
        parts += [_block_md(b) for b in s.blocks]
    if report.figures:
        parts.append("## Figures\n")
        parts += [f"![{f.caption}]({f.file})\n" for f in report.figures]
    return "\n".join(parts)


def inline_html(text: str) -> str:
    """Markdown inline text as HTML (raw HTML escaped)."""
    from ..io.markdown import markdown_to_html

    out = markdown_to_html(text).strip()
    if out.startswith("<p>") and out.endswith("</p>") and out.count("<p>") == 1:
        out = out[3:-4]
    return out


def _block_html(block: Block) -> str:
    if isinstance(block, Paragraph):
        return f"<p>{inline_html(block.text)}</p>"
    head = "".join(f"<th>{inline_html(h)}</th>" for h in block.header)
    body = "".join("<tr>" + "".join(f"<td>{inline_html(c)}</td>" for c in r) + "</tr>" for r in block.rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def to_html(report: Report, level: int = 3, figure: Callable[[Figure], str] | None = None) -> str:
    """The report's text for the page: introduction, notes on the comparison, sections (headings at
    ``level``), and the figures through ``figure`` when given (the page shows title, table and figures
    itself, so without ``figure`` they are left out)."""
    h = f"h{level}"
    parts = [_block_html(b) for b in report.intro]
    if report.comparison_notes:
        parts.append(f"<{h}>Notes on the comparison</{h}>")
        parts += [_block_html(b) for b in report.comparison_notes]
    for s in report.sections:
        parts.append(f"<{h}>{html.escape(s.title)}</{h}>")
        parts += [_block_html(b) for b in s.blocks]
    if figure is not None and report.figures:
        parts.append(f"<{h}>Figures</{h}>")
        parts += [figure(f) for f in report.figures]
    return "\n".join(parts)

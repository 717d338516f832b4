"""A study's report as data, rendered to ``report.md`` and to its section of the HTML page from one source.

A :class:`Report` holds the study's title, an introduction, the published-versus-reproduced rows
(:class:`~h2loop.studies.comparison.Row`), the study's own sections (paragraphs of Markdown inline text, lists
and tables) and its figures with their captions. :func:`to_markdown` writes ``report.md``;
:func:`to_html` renders the same report for the page, which shows the comparison table and the figures itself
(coloured, embedded), so nothing is read back from ``report.md``. Inline text (``**bold**``, ``*em*``,
```code```) is rendered by markdown-it-py (:func:`h2loop.io.markdown.markdown_to_html`).
"""

from __future__ import annotations

import dataclasses
import html
from collections.abc import Callable

from .comparison import Row, markdown_table

__all__ = ["Paragraph", "Items", "Table", "Section", "Comparison", "Figure", "Report", "to_markdown", "to_html",
           "inline_html"]


@dataclasses.dataclass(frozen=True)
class Paragraph:
    """A paragraph of Markdown inline text."""

    text: str


@dataclasses.dataclass(frozen=True)
class Items:
    """A bulleted list of Markdown inline items."""

    items: tuple[str, ...]


@dataclasses.dataclass(frozen=True)
class Table:
    """A table of text cells (inline Markdown allowed)."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


Block = Paragraph | Items | Table


@dataclasses.dataclass(frozen=True)
class Section:
    """A titled section of the report."""

    title: str
    blocks: tuple[Block, ...]


@dataclasses.dataclass(frozen=True)
class Comparison:
    """Where the published-versus-reproduced table stands among the sections, with the text before it (how
    to read it) and after it; the page shows that text under "Notes on the comparison"."""

    title: str = "Published versus reproduced"
    before: tuple[Block, ...] = ()
    after: tuple[Block, ...] = ()


@dataclasses.dataclass(frozen=True)
class Figure:
    """A figure the study wrote: its file name (in the study's folder) and its caption."""

    file: str
    caption: str


@dataclasses.dataclass(frozen=True)
class Report:
    """Everything a study's report says: title, introduction, sections, figures, and the published-versus-
    reproduced ``rows``, shown where a :class:`Comparison` stands among the sections (first when none does).
    """

    title: str
    intro: tuple[Block, ...] = ()
    rows: tuple[Row, ...] = ()
    sections: tuple[Section | Comparison, ...] = ()
    figures: tuple[Figure, ...] = ()

    @property
    def parts(self) -> tuple[Section | Comparison, ...]:
        """The sections with the comparison in its place."""
        if any(isinstance(s, Comparison) for s in self.sections):
            return self.sections
        return ((Comparison(),) if self.rows else ()) + self.sections


def _block_md(block: Block) -> str:
    if isinstance(block, Paragraph):
        return block.text + "\n"
    if isinstance(block, Items):
        return "".join(f"- {i}\n" for i in block.items)
    lines = ["| " + " | ".join(block.header) + " |", "|" + "---|" * len(block.header)]
    lines += ["| " + " | ".join(r) + " |" for r in block.rows]
    return "\n".join(lines) + "\n"


def to_markdown(report: Report) -> str:
    """``report.md``: title, introduction, the comparison table and its notes, the sections, the figures."""
    parts = [f"# {report.title}\n"]
    parts += [_block_md(b) for b in report.intro]
    for s in report.parts:
        parts.append(f"## {s.title}\n")
        if isinstance(s, Comparison):
            parts += [_block_md(b) for b in s.before]
            parts += [markdown_table(report.rows)] if report.rows else []
            parts += [_block_md(b) for b in s.after]
        else:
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
    if isinstance(block, Items):
        return "<ul>" + "".join(f"<li>{inline_html(i)}</li>" for i in block.items) + "</ul>"
    head = "".join(f"<th>{inline_html(h)}</th>" for h in block.header)
    body = "".join("<tr>" + "".join(f"<td>{inline_html(c)}</td>" for c in r) + "</tr>" for r in block.rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def to_html(report: Report, level: int = 3, figure: Callable[[Figure], str] | None = None) -> str:
    """The report's text for the page: introduction, notes on the comparison, sections (headings at
    ``level``), and the figures through ``figure`` when given (the page shows title, table and figures
    itself, so without ``figure`` they are left out)."""
    h = f"h{level}"
    parts = [_block_html(b) for b in report.intro]
    for s in report.parts:
        if isinstance(s, Comparison):
            if s.before or s.after:
                parts.append(f"<{h}>Notes on the comparison</{h}>")
                parts += [_block_html(b) for b in (*s.before, *s.after)]
            continue
        parts.append(f"<{h}>{html.escape(s.title)}</{h}>")
        parts += [_block_html(b) for b in s.blocks]
    if figure is not None and report.figures:
        parts.append(f"<{h}>Figures</{h}>")
        parts += [figure(f) for f in report.figures]
    return "\n".join(parts)

"""Markdown to HTML for h2loop's reports, by markdown-it-py (CommonMark with pipe tables).

Two additions to the plain rendering, both for the report page: an image that stands alone in its paragraph
becomes a ``<figure>`` with its alt text as the caption, and images are rendered by a callback (the page embeds
the PNG as base64); headings can be demoted to nest a report inside a page. Raw HTML in the source is escaped,
not passed through.
"""

from __future__ import annotations

import html

from markdown_it import MarkdownIt

__all__ = ["markdown_to_html"]


def _plain_image(src: str, alt: str) -> str:
    return f'<img src="{html.escape(src)}" alt="{html.escape(alt)}">'


def _parser(image, shift: int) -> MarkdownIt:
    md = MarkdownIt("commonmark", {"html": False}).enable("table")

    def render_image(self, tokens, idx, options, env):
        tok = tokens[idx]
        alt = self.renderInlineAsText(tok.children or [], options, env)
        img = image(tok.attrGet("src") or "", alt)
        if tok.meta.get("figure"):
            caption = md.renderInline(tok.content or alt)
            return f"<figure>{img}<figcaption>{caption}</figcaption></figure>\n"
        return img

    def heading(self, tokens, idx, options, env):
        tok = tokens[idx]
        level = min(int(tok.tag[1]) + shift, 6)
        return f"<h{level}>" if tok.nesting == 1 else f"</h{level}>\n"

    md.add_render_rule("image", render_image)
    if shift:
        md.add_render_rule("heading_open", heading)
        md.add_render_rule("heading_close", heading)
    return md


def _mark_figures(tokens) -> None:
    """An image alone in a paragraph (or in a list item's paragraph) renders as a figure, not inside ``<p>``."""
    for i in range(len(tokens) - 2):
        opening, inline, closing = tokens[i:i + 3]
        if opening.type != "paragraph_open" or closing.type != "paragraph_close" or inline.type != "inline":
            continue
        kids = [c for c in inline.children or [] if not (c.type == "text" and not c.content.strip())]
        if len(kids) == 1 and kids[0].type == "image":
            kids[0].meta["figure"] = True
            opening.hidden = closing.hidden = True


def markdown_to_html(md: str, image=None, shift: int = 0) -> str:
    """Render ``md``; ``image(src, alt) -> html`` renders images (default: a plain ``<img>``).

    ``shift`` demotes every heading by that many levels (to nest a report inside a page).
    """
    parser = _parser(image or _plain_image, shift)
    tokens = parser.parse(md)
    _mark_figures(tokens)
    return parser.renderer.render(tokens, parser.options, {})

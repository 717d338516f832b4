"""The one way h2loop makes and saves a matplotlib figure.

:func:`figure` makes a figure outside pyplot (:mod:`.headless`: the caller's matplotlib backend is never
changed); :func:`save` lays it out, writes it as a PNG atomically (:func:`h2loop.io.atomic.atomic_path`: a
reader never sees half a file, and an interrupted write leaves the old one) and frees it. A figure module
draws between the two.
"""

from __future__ import annotations

from pathlib import Path

from ..io.atomic import atomic_path

__all__ = ["figure", "save", "DPI"]

DPI = 110
"""Resolution of h2loop's PNG figures [dots per inch]."""


def figure(nrows: int = 1, ncols: int = 1, *, figsize=None, layout=None, **kwargs):
    """``(figure, axes)`` as :func:`matplotlib.pyplot.subplots`, on a figure that belongs to no backend."""
    from . import headless

    return headless.subplots(nrows, ncols, figsize=figsize, layout=layout, **kwargs)


def save(fig, path, *, dpi: int = DPI, tight_layout: bool = False, bbox_tight: bool = False) -> Path:
    """Write ``fig`` to ``path`` as a PNG (atomically) and free it; return the path.

    ``tight_layout`` runs :meth:`~matplotlib.figure.Figure.tight_layout` first; ``bbox_tight`` crops the
    image to its artists (``bbox_inches="tight"``).
    """
    from . import headless

    path = Path(path)
    if tight_layout:
        fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, **({"bbox_inches": "tight"} if bbox_tight else {}))
    headless.close(fig)
    return path

"""Matplotlib figures without pyplot: the studies and sweep plots draw here, so h2loop never selects a backend.

``matplotlib.use("Agg")`` (or importing pyplot) changes the process-wide backend of whoever imported h2loop — a
user's notebook or GUI session would lose its interactive backend on importing a study. A
:class:`matplotlib.figure.Figure` made directly belongs to no backend and no pyplot registry: ``savefig`` picks
the renderer for the file format (Agg for PNG) and the figure is freed with its last reference. This module
offers the few pyplot calls the plotting code uses (``subplots``, ``close``, ``get_cmap``, ``rcParams``) on
such figures, so ``from ..plot import headless as plt`` is the whole change at a call site.
"""

from __future__ import annotations

__all__ = ["subplots", "close", "get_cmap"]  # and rcParams, read through __getattr__


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, layout=None, **kwargs):
    """``(figure, axes)`` as :func:`matplotlib.pyplot.subplots`, on a figure outside pyplot."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout=layout)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def close(fig) -> None:
    """Drop the figure's artists (nothing else holds it: it is in no pyplot registry)."""
    fig.clear()


def get_cmap(name: str):
    """The registered colormap ``name``."""
    import matplotlib

    return matplotlib.colormaps[name]


def __getattr__(name):
    if name == "rcParams":
        import matplotlib

        return matplotlib.rcParams
    raise AttributeError(name)

"""The overview figure of a run: the key signals against time, one panel each.

Drawn by :mod:`h2loop.plot.raster` (Pillow) rather than matplotlib: ``h2loop run`` of a small scenario
spends ~0.03 s on it instead of ~0.6-1.0 s (matplotlib's import, layout and rendering), so the figure is no
longer the largest part of the command's start-up-dominated wall time.
"""

from __future__ import annotations

from pathlib import Path

from ..io.atomic import atomic_path

__all__ = ["overview_figure"]


def overview_figure(traj, columns=(), path=None, title: str = ""):
    """Plot ``columns`` (labels; default the first four non-time columns) of ``traj``; save to ``path``.

    Returns the path written, or the ``PIL.Image`` when ``path`` is None.
    """
    from .raster import line_panels

    cols = [c for c in columns if c in traj.columns] or [c for c in traj.names if c != "time [s]"][:4]
    img = line_panels(traj.t, [(c, traj[c]) for c in cols], title=title)
    if path is None:
        return img
    with atomic_path(path) as tmp:
        img.save(tmp, format="PNG", dpi=(110, 110), compress_level=6)
    return Path(path)

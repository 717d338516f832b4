"""Figures of a sweep: a metric as a heat map over two parameters, and a parallel-coordinates plot."""

from __future__ import annotations

import numpy as np

from ..core.errors import UnknownNameError
from .figure import figure, save

__all__ = ["heatmap", "parallel_coordinates"]


def _col(df, name, kind):
    if name not in df.columns:
        raise UnknownNameError(kind, name, [c for c in df.columns if c not in ("key", "status", "message")])
    return df[name].to_numpy(dtype=float)


def heatmap(df, x: str, y: str, metric: str, path):
    """Mean of ``metric`` on the (x, y) grid of parameter values (successful designs only)."""
    ok = df[df["status"] == "ok"]
    xv, yv, mv = _col(ok, x, "parameter"), _col(ok, y, "parameter"), _col(ok, f"metric:{metric}", "metric")
    xs, ys = np.unique(xv), np.unique(yv)
    grid = np.full((ys.size, xs.size), np.nan)
    for i, yy in enumerate(ys):
        for j, xx in enumerate(xs):
            m = (xv == xx) & (yv == yy)
            if m.any():
                grid[i, j] = mv[m].mean()
    fig, ax = figure(figsize=(6.5, 4.8))
    im = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=ax, label=metric)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(f"{metric} over {x} × {y}")
    return save(fig, path, tight_layout=True)


def parallel_coordinates(df, columns, metric: str, path):
    """One line per design across the normalised ``columns``, coloured by ``metric``."""
    from . import headless

    ok = df[df["status"] == "ok"]
    cols = list(columns) + [f"metric:{metric}"]
    data = np.stack([_col(ok, c, "column") for c in cols], axis=1)
    lo, hi = data.min(axis=0), data.max(axis=0)
    z = (data - lo) / np.where(hi > lo, hi - lo, 1.0)
    fig, ax = figure(figsize=(7.5, 4.5))
    cmap = headless.get_cmap("viridis")
    for row in z:
        ax.plot(range(len(cols)), row, color=cmap(row[-1]), alpha=0.35, lw=0.8)
    ax.set_xticks(range(len(cols)), [c.removeprefix("metric:") for c in cols], rotation=20)
    ax.set_ylabel("normalised value")
    ax.set_title(f"designs coloured by {metric}")
    return save(fig, path, tight_layout=True)

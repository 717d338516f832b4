"""Outputs evaluated on logged samples: what the engine did not log, computed afterwards with numpy.

A plant logs only what its controllers measure inside the engine (each logged output costs a little every
tick); every other output is a pure function of ``(t, x, u)``, so it is evaluated on the logged samples with
numpy through the plant's :meth:`~h2loop.core.plant.AbstractPlant.evaluate_outputs` (nothing to compile).
"""

from __future__ import annotations

from collections.abc import Mapping

import jax
import numpy as np

from ..core.composite import Composite

__all__ = ["output_columns"]


def output_columns(plant, columns: Mapping, params=None) -> dict:
    """Every output of ``plant`` (for a :class:`~h2loop.core.Composite`, of every component) as
    ``{label: array}``.

    Parameters
    ----------
    plant : AbstractPlant
    columns : mapping of label to array
        ``time [s]``, the states and the inputs (shape ``(n,)``, or ``(N, n)`` for a batch of ``N`` designs).
    params : pytree, optional
        The plant parameters of the run (leading axis ``N`` for a batch); default ``plant.params``.
    """
    t = np.asarray(columns["time [s]"], dtype=float)
    x = np.stack([np.asarray(columns[v.label], dtype=float) for v in plant.states])
    u = np.stack([np.asarray(columns[v.label], dtype=float) for v in plant.inputs]) if plant.inputs else \
        np.zeros((0,) + t.shape)
    p = plant.params if params is None else params
    p = jax.tree_util.tree_map(lambda a: np.asarray(a, dtype=float), p)
    if t.ndim == 2:  # per-design parameters against (design, sample) columns
        p = jax.tree_util.tree_map(lambda a: np.reshape(a, (-1, 1)) if np.ndim(a) else a, p)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # NaN rows of failed designs
        if isinstance(plant, Composite):
            labelled = plant.named_outputs(t, x, u, p, np)
        else:
            out = plant.evaluate_outputs(t, x, u, p, np)
            labelled = {v.label: out[i] for i, v in enumerate(plant.outputs)}
    return {k: np.asarray(a, dtype=float) if np.shape(a) == t.shape else np.broadcast_to(a, t.shape).copy()
            for k, a in labelled.items()}

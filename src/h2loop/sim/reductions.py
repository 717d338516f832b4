"""Running reductions: maxima, minima, means, final values and time integrals computed inside the loop.

A sweep that needs only a few numbers per design asks for them instead of the logged rows: every tick's sample
``(t_n⁺, x_n, u_n, y_n, ...)`` — the row the engine would log, ``n = 0 … N`` — updates an accumulator in the
loop's carry, and nothing else is kept. Definitions over the samples ``v_n`` of a column at ``t_n = nT``:

=============  ==========================================================================
``max``        ``max_n v_n``
``min``        ``min_n v_n``
``final``      ``v_N`` (the sample at the end of the run)
``integral``   ``Σ_n T (v_n + v_{n+1}) / 2`` (trapezoid rule over the ticks) [column unit × s]
``mean``       ``integral / (N T)`` (time average)
=============  ==========================================================================
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Mapping

import jax.numpy as jnp

from ..core.errors import ParameterError, UnknownNameError

__all__ = ["REDUCTIONS", "Reductions", "make_reductions", "acc_init", "acc_update", "acc_values"]

REDUCTIONS = ("max", "min", "mean", "final", "integral")
"""The reductions a run may ask for."""


@dataclasses.dataclass(frozen=True)
class Reductions:
    """Validated request: ``(column label, reduction)`` pairs and the row indices they read (static)."""

    keys: tuple[tuple[str, str], ...]
    index: tuple[int, ...]  # row index of each key's column


def make_reductions(spec: Mapping, columns: tuple[str, ...]) -> Reductions:
    """Check ``{column: reduction or reductions}`` against the run's columns and :data:`REDUCTIONS`.

    A column is named by its label (``"speed [m/s]"``) or its name (``"speed"``); the keys use the label.
    """
    if not isinstance(spec, Mapping) or not spec:
        raise ParameterError("reductions", spec, "a non-empty mapping {column label: reduction(s)}")
    keys, index = [], []
    names = {c.split(" [")[0]: c for c in columns}
    for label, ops in spec.items():
        label = label if label in columns else names.get(label, label)
        if label not in columns:
            raise UnknownNameError("column (reductions)", label, list(columns))
        for op in (ops,) if isinstance(ops, str) else tuple(ops):
            if op not in REDUCTIONS:
                near = difflib.get_close_matches(str(op), REDUCTIONS, n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else ""
                raise ParameterError(f"reductions[{label!r}]", op, "one of " + ", ".join(REDUCTIONS) + hint)
            keys.append((label, op))
            index.append(columns.index(label))
    return Reductions(tuple(keys), tuple(index))


def acc_init(red: Reductions):
    """Accumulator before the first sample: ``(max, min, integral, last)``."""
    z = jnp.zeros(len(red.index))
    return z - jnp.inf, z + jnp.inf, z, z


def acc_update(red: Reductions, acc, row, tick: float, n):
    """Accumulator after the sample ``row`` of tick ``n`` (the trapezoid starts at n = 1)."""
    mx, mn, integral, last = acc
    v = row[jnp.asarray(red.index)]
    integral = integral + jnp.where(n > 0, 0.5 * tick * (last + v), 0.0)
    return jnp.maximum(mx, v), jnp.minimum(mn, v), integral, v


def acc_values(red: Reductions, acc, duration: float):
    """The requested values, one per key, stacked in :attr:`Reductions.keys` order."""
    mx, mn, integral, last = acc
    by_op = {"max": mx, "min": mn, "integral": integral, "mean": integral / duration, "final": last}
    return jnp.stack([by_op[op][i] for i, (_, op) in enumerate(red.keys)])

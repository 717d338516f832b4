"""Running reductions: maxima, minima, means, final values and time integrals computed inside the loop.

A sweep that needs only a few numbers per design asks for them instead of the logged rows: every tick's sample
``(t_n⁺, x_n, u_n, y_n, ...)`` — the row the engine would log, ``n = 0 … N`` — updates an accumulator in the
loop's carry, and nothing else is kept. Definitions over the samples ``v_n`` of a column at ``t_n = nT``:

===============  ==========================================================================
``max``          ``max_n v_n``
``min``          ``min_n v_n``
``final``        ``v_N`` (the sample at the end of the run)
``integral``     ``Σ_n T (v_n + v_{n+1}) / 2`` (trapezoid rule over the ticks) [column unit × s]
``mean``         ``integral / (N T)`` (time average)
``sample_mean``  ``Σ_n v_n / (N + 1)``: the arithmetic mean of the samples (numpy's ``mean`` of the logged column)
===============  ==========================================================================

``max``, ``min`` and ``sample_mean`` may be restricted to a window ``[a, b)`` [s] of sample times, requested as
``(op, a, b)``: the samples with ``a − ε ≤ t_n < b − ε``, ``ε = 1e-9 max(1, |b|)`` (a window must hold at
least one sample). Besides the row's columns, a request may name any output of the plant that the engine does not
log (for a :class:`~h2loop.core.Composite`, any component's output by its public label): it is evaluated from
``(t_n, x_n, u_n)`` in the loop by the plant's own output equations.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping

import jax.numpy as jnp

from ..core.composite import Composite
from ..core.errors import ParameterError, UnknownNameError

__all__ = ["REDUCTIONS", "WINDOWED", "Reductions", "make_reductions", "plant_output_labels", "window_bounds",
           "derive", "acc_init", "acc_update", "acc_values"]

REDUCTIONS = ("max", "min", "mean", "final", "integral", "sample_mean")
"""The reductions a run may ask for."""
WINDOWED = ("max", "min", "sample_mean")
"""The reductions that may be restricted to a window of sample times, ``(op, a, b)``."""


@dataclasses.dataclass(frozen=True)
class Reductions:
    """Validated request (static): the keys, the row index each reads, windows, and the plant outputs evaluated
    in the loop.

    ``keys``: ``(label, op)`` or, for a window, ``(label, op, a, b)``; ``index``: the key's column in the row
    extended by ``derived`` (plant output labels appended after the logged columns, in this order).
    """

    keys: tuple[tuple, ...]
    index: tuple[int, ...]
    windows: tuple[tuple[float, float], ...] = ()
    derived: tuple[str, ...] = ()


def plant_output_labels(plant) -> tuple[str, ...]:
    """Every output label of ``plant`` that the loop can evaluate from ``(t, x, u)`` (all components' for a
    composite)."""
    if isinstance(plant, Composite):
        return tuple(plant._labels.values())
    return tuple(v.label for v in plant.outputs)


def _is_windowed(op) -> bool:
    """``(op, a, b)``: a name and two numbers (a tuple of three names is three reductions)."""
    return isinstance(op, tuple | list) and len(op) == 3 and isinstance(op[0], str) and not any(
        isinstance(v, str) for v in op[1:])


def _ops(label, ops):
    """``(op, window or None)`` of each reduction asked for ``label``: a name, ``(op, a, b)``, or a list of them."""
    for op in (ops,) if isinstance(ops, str) or _is_windowed(ops) else tuple(ops):
        window = None
        if isinstance(op, tuple | list):
            ok = _is_windowed(op) and op[0] in WINDOWED and all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in op[1:])
            if not ok or not op[1] < op[2]:
                raise ParameterError(f"reductions[{label!r}]", op, "(op, a, b) with op one of " + ", ".join(
                    WINDOWED) + " and a window a < b [s]")
            op, window = op[0], (float(op[1]), float(op[2]))
        if op not in REDUCTIONS:
            near = difflib.get_close_matches(str(op), REDUCTIONS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise ParameterError(f"reductions[{label!r}]", op, "one of " + ", ".join(REDUCTIONS) + hint)
        yield op, window


def window_bounds(window) -> tuple[float, float]:
    """The sample-time bounds ``(a − ε, b − ε)`` of a window ``[a, b)``, ``ε = 1e-9 max(1, |b|)``."""
    a, b = window
    eps = 1e-9 * max(1.0, abs(b)) if math.isfinite(b) else 0.0
    return a - eps, b - eps


def make_reductions(spec: Mapping, columns: tuple[str, ...], outputs: tuple[str, ...] = ()) -> Reductions:
    """Check ``{column: reduction or reductions}`` against the run's columns and :data:`REDUCTIONS`.

    A column is named by its label (``"speed [m/s]"``) or its name (``"speed"``); the keys use the label.
    ``outputs``: plant output labels not among ``columns`` that may be asked for (evaluated in the loop).
    """
    if not isinstance(spec, Mapping) or not spec:
        raise ParameterError("reductions", spec, "a non-empty mapping {column label: reduction(s)}")
    keys, index, windows, derived = [], [], [], []
    known = tuple(columns) + tuple(o for o in outputs if o not in columns)
    names = {c.split(" [")[0]: c for c in known}
    for label, ops in spec.items():
        label = label if label in known else names.get(label, label)
        if label not in known:
            raise UnknownNameError("column (reductions)", label, list(known))
        if label not in columns and label not in derived:
            derived.append(label)
        col = columns.index(label) if label in columns else len(columns) + derived.index(label)
        for op, window in _ops(label, ops):
            keys.append((label, op) if window is None else (label, op, *window))
            index.append(col)
            windows.append(window or (-math.inf, math.inf))
    return Reductions(tuple(keys), tuple(index), tuple(windows), tuple(derived))


def derive(plant, red: Reductions, row, p):
    """``row`` extended by the plant outputs ``red.derived`` evaluated at its ``(t, x, u)``."""
    if not red.derived:
        return row
    ns, ni = len(plant.states), len(plant.inputs)
    t, x, u = row[0], row[1:1 + ns], row[1 + ns:1 + ns + ni]
    if isinstance(plant, Composite):
        named = plant.named_outputs(t, x, u, p, jnp)
    else:
        out = plant.evaluate_outputs(t, x, u, p, jnp)
        named = {v.label: out[i] for i, v in enumerate(plant.outputs)}
    extra = jnp.stack([jnp.asarray(named[label], dtype=float).reshape(()) for label in red.derived])
    return jnp.concatenate([row, extra])


def acc_init(red: Reductions):
    """Accumulator before the first sample: ``(max, min, integral, last, sum, count)``."""
    z = jnp.zeros(len(red.index))
    return z - jnp.inf, z + jnp.inf, z, z, z, z


def _inside(red: Reductions, t):
    """Whether the sample at ``t`` lies in each key's window (None: no key has one)."""
    if all(w == (-math.inf, math.inf) for w in red.windows):
        return None
    bounds = [window_bounds(w) for w in red.windows]
    return (t >= jnp.asarray([a for a, _ in bounds])) & (t < jnp.asarray([b for _, b in bounds]))


def acc_update(red: Reductions, acc, row, tick: float, n):
    """Accumulator after the sample ``row`` of tick ``n`` (the trapezoid starts at n = 1)."""
    mx, mn, integral, last, total, count = acc
    v = row[jnp.asarray(red.index)]
    integral = integral + jnp.where(n > 0, 0.5 * tick * (last + v), 0.0)
    inside = _inside(red, row[0])
    if inside is None:
        return jnp.maximum(mx, v), jnp.minimum(mn, v), integral, v, total + v, count + 1.0
    return (jnp.where(inside, jnp.maximum(mx, v), mx), jnp.where(inside, jnp.minimum(mn, v), mn), integral, v,
            jnp.where(inside, total + v, total), count + inside)


def acc_values(red: Reductions, acc, duration: float):
    """The requested values, one per key, stacked in :attr:`Reductions.keys` order."""
    mx, mn, integral, last, total, count = acc
    by_op = {"max": mx, "min": mn, "integral": integral, "mean": integral / duration, "final": last,
             "sample_mean": total / count}
    return jnp.stack([by_op[key[1]][i] for i, key in enumerate(red.keys)])

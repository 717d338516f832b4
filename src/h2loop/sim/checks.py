"""Checks of what ``simulate`` and ``batch`` are given, before anything is traced.

Parameter pytrees must have the structure of the defaults (``plant.params``, each controller's ``params``):
the first key that is unknown or missing is named with the valid ones, and a leaf that is not a number is
named with its value. Every signal of the scenario must be used (a plant input) or logged (a new name, then a
column of the trajectory); a signal that would silently do nothing is refused.
"""

from __future__ import annotations

import jax
import numpy as np

from ..core.errors import H2loopError, UnknownNameError

__all__ = ["check_params", "check_signals"]


def _name(path) -> str:
    parts = []
    for k in path:
        if isinstance(k, jax.tree_util.DictKey):
            parts.append(str(k.key))
        elif isinstance(k, jax.tree_util.SequenceKey):
            parts.append(f"[{k.idx}]")
        elif isinstance(k, jax.tree_util.GetAttrKey):
            parts.append(k.name)
        else:
            parts.append(str(k))
    return ".".join(parts).replace(".[", "[") or "(the whole tree)"


def check_params(given, default, what: str):
    """Raise an h2loop error when pytree ``given`` differs from ``default`` in its keys or holds a non-number."""
    g_leaves, g_def = jax.tree_util.tree_flatten_with_path(given)
    d_leaves, d_def = jax.tree_util.tree_flatten_with_path(default)
    g_names = [_name(p) for p, _ in g_leaves]
    d_names = [_name(p) for p, _ in d_leaves]
    known = set(d_names)
    for n in g_names:
        if n not in known:
            raise UnknownNameError(f"key in {what}", n, d_names)
    have = set(g_names)
    for n in d_names:
        if n not in have:
            raise H2loopError(f"{what} lacks the key {n!r}; it needs every key of the default: "
                              + ", ".join(d_names))
    if g_def != d_def:
        raise H2loopError(f"{what} has the keys of the default but another structure: {g_def} (expected "
                          f"{d_def})")
    for n, (_, leaf) in zip(g_names, g_leaves, strict=True):
        if isinstance(leaf, jax.Array):
            continue
        try:
            a = np.asarray(leaf)
            ok = a.dtype.kind in "biuf"
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise H2loopError(f"{what}[{n!r}] = {leaf!r} is not a number (valid: a number or an array of "
                              "numbers)")


def check_signals(plan, scenario):
    """Every scenario signal drives a plant input or is logged as a column; else an error naming it."""
    used = set(plan.input_names) | set(plan.extra_keys)
    for name in scenario.signals:
        if name not in used:
            raise H2loopError(
                f"signal {name!r} of the scenario would be ignored: a controller writes that name, or a state "
                "or output of the plant has its label; valid signals are the plant inputs ("
                + ", ".join(plan.input_names) + ") or new names (they are logged)")

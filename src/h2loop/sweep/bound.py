"""A chunk of designs that vary only bound numbers, stacked in one pass (no per-design parameter trees).

When every varied key of a chunk is a number of the built system (its :class:`~h2loop.core.declare.Binding`
feeds it), a design changes leaves of the reference system's parameter pytrees and nothing else. Instead of
copying the trees once per design and stacking the copies, the reference trees are broadcast to the chunk's
length once and each varied key's leaves are set to the column of its values: the same batched pytree
(dtypes, shapes, values) as :func:`h2loop.sim.stack` of the per-design trees, at a cost that does not grow
with the size of the trees. Each value is still validated one by one against its key's range, and a design
with a value out of range is reported ``invalid`` alone.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import H2loopError
from ..sim import stack
from .designs import design_key

__all__ = ["all_bound", "bound_chunk"]


def all_bound(system, chunk: list[dict]) -> bool:
    """Whether every design of ``chunk`` varies the same keys, each one a bound number of ``system``."""
    if system.binding is None or not chunk:
        return False
    keys = chunk[0].keys()
    return all(k in system.binding for k in keys) and all(d.keys() == keys for d in chunk)


def bound_chunk(spec, system, chunk: list[dict], fingerprint: str):
    """``(rows, valid, trees)`` of ``chunk``: a result row per design, the indices of the valid ones, and
    ``(plant_params, controller_params)`` of the valid designs padded to ``spec.chunk_size`` with the first
    (``None`` when no design is valid)."""
    params = spec.base.params
    rows, valid, values = [], [], []
    for design in chunk:
        row = {"key": design_key(fingerprint, design), **design, "status": "ok", "message": ""}
        try:  # the checks of ParameterSet.with_overrides: key, type, range
            values.append({k: params.parameter(k).check(v, k) for k, v in design.items()})
        except H2loopError as e:
            row.update(status="invalid", message=str(e))
            rows.append(row)
            continue
        valid.append(len(rows))
        rows.append(row)
    if not valid:
        return rows, valid, None
    values += [values[0]] * max(spec.chunk_size - len(values), 0)
    n = len(values)
    one = stack([system.trees])  # the reference numbers as a batch of one (dtypes as sim.stack gives them)
    trees = jax.tree_util.tree_map(lambda a: np.broadcast_to(np.asarray(a), (n, *a.shape[1:])), one)
    cols = {k: np.asarray([v[k] for v in values], dtype=float) for k in values[0]}  # bools as 0/1, as bound
    trees = jax.tree_util.tree_map(jnp.asarray, system.binding.apply(trees, cols))
    return rows, valid, (trees[0], tuple(trees[1:]))

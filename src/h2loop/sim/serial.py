"""``serial_under_vmap(fn)``: a function that ``jax.vmap`` runs design after design instead of vectorising.

Some right-hand sides run slower per design when vectorised over a batch than alone: the chain's 285-state
reformer, whose node arrays gain a leading design axis and are re-laid out (transposed) inside every call,
costs about three times as much per design under ``vmap`` as in a single run on XLA's CPU backend. Wrapped in
:func:`serial_under_vmap`, a batched call becomes ``lax.map`` over the designs, each one the unbatched
computation (the same operations as a single run), while the code around it stays vectorised.
"""

from __future__ import annotations

import jax

__all__ = ["serial_under_vmap"]


def serial_under_vmap(fn):
    """``fn`` (positional array arguments, pytrees allowed) with a batching rule that maps it over the designs.

    Unbatched arguments are shared by every design; every output comes back batched. Only ``vmap`` is given a
    rule: the result is not meant to be differentiated.
    """
    wrapped = jax.custom_batching.custom_vmap(fn)

    @wrapped.def_vmap
    def rule(axis_size, in_batched, *args):
        leaves, tree = jax.tree_util.tree_flatten(args)
        flags = jax.tree_util.tree_leaves(in_batched)
        stacked = [leaf for leaf, b in zip(leaves, flags, strict=True) if b]

        def one(own):
            it = iter(own)
            full = [next(it) if b else leaf for leaf, b in zip(leaves, flags, strict=True)]
            return fn(*jax.tree_util.tree_unflatten(tree, full))

        out = jax.lax.map(one, stacked)
        return out, jax.tree_util.tree_map(lambda _: True, out)

    return wrapped

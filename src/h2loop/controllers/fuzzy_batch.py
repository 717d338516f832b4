"""Large batches through a :class:`~h2loop.controllers.MamdaniFIS` outside ``jit``: in chunks, on every core.

One evaluation over 10⁶ points at once materialises every intermediate (memberships, firing strengths,
threshold indices) as a 10⁶-long array: the work becomes memory-bound. Here the flattened, broadcast inputs
are padded to whole chunks of :data:`CHUNK` points (the padding, zeros, is dropped afterwards), each chunk
evaluated by one compiled ``lax.map`` body that stays in cache, and the chunks split into one contiguous
share per worker thread (JAX releases the GIL while compiled code runs, so on a CPU the shares run on
separate cores). The numbers are those of the unchunked evaluation: every point is computed by the same
program, independently of the others.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

__all__ = ["CHUNK", "evaluate_chunked", "workers"]

CHUNK = 16384
"""Points per chunk of a batched evaluation (the inner path's sweet spot: ~130 kB per intermediate)."""


@eqx.filter_jit
def _chunks(fis, *xs):  # xs: (n_chunks, CHUNK) each; compiled once per system and share size
    return jax.lax.map(lambda cols: fis._call(*cols), xs)


def workers() -> int:
    """Threads for a batched evaluation: the CPU cores on a CPU backend, else one (a GPU takes it whole)."""
    if jax.default_backend() != "cpu":
        return 1
    return max(1, min(len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1,
                      8))


def evaluate_chunked(fis, xs):
    """``fis(*xs)`` for concrete arrays ``xs`` (broadcast against each other), chunked over the threads."""
    shape = np.broadcast_shapes(*(np.shape(x) for x in xs))
    n = math.prod(shape)
    k = workers()
    per = -(-n // (CHUNK * k))  # chunks per worker
    total = per * k * CHUNK
    flat = []
    for x in xs:
        a = np.broadcast_to(np.asarray(x, dtype=float), shape).reshape(-1)
        flat.append(np.concatenate([a, np.zeros(total - n)]).reshape(k, per, CHUNK))
    if k == 1:
        out = np.asarray(_chunks(fis, *(jnp.asarray(f[0]) for f in flat)))[None]
    else:
        def share(i):
            return np.asarray(_chunks(fis, *(jnp.asarray(f[i]) for f in flat)))

        with ThreadPoolExecutor(max_workers=k) as pool:
            out = np.stack(list(pool.map(share, range(k))))
    return jnp.asarray(out.reshape(-1)[:n].reshape(shape))

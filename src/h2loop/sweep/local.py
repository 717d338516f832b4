"""The local backend: chunks run in a small thread pool (JAX releases the GIL while a compiled batch runs, so
two chunks keep both cores busy); each finished chunk is written before the next result is reported.

The first chunks are submitted together: the first calls to compile the batch wait for one compilation (JAX
compiles a function once for concurrent callers) and then share it. Running the first chunk alone instead left a
core idle for a whole chunk (the chain's buffer sweep: 10 chunks of 50 one-hour rides took 6 rounds instead of 5).
At most ``2 × workers`` chunks are submitted and not yet written (:data:`WINDOW`): a chunk that finishes before an
earlier one waits in memory until that one is written, so the memory stays bounded by a few chunks however many
the sweep has, and a worker never idles behind one slow chunk while the window has room.
"""

from __future__ import annotations

import collections
import itertools
import os
from concurrent.futures import ThreadPoolExecutor

from ..run import prepare
from .dataset import write_part
from .designs import sweep_fingerprint
from .runner import run_chunk

__all__ = ["run_local", "WINDOW"]

WINDOW = 2
"""Chunks submitted and not yet written, per worker thread."""


def run_local(spec, out_dir, chunks, workers=None):
    """Run ``chunks`` of ``spec``; yield the list of statuses of each chunk as it is recorded."""
    if not chunks:
        return
    ref = prepare(spec.base)
    tag = sweep_fingerprint(spec)
    n = workers or min(2, os.cpu_count() or 1)
    if n <= 1 or len(chunks) == 1:
        for chunk in chunks:
            rows = run_chunk(spec, chunk, ref)
            write_part(out_dir, rows, tag)
            yield [r["status"] for r in rows]
        return
    todo = iter(chunks)
    with ThreadPoolExecutor(max_workers=n) as pool:
        pending = collections.deque(pool.submit(run_chunk, spec, c, ref) for c in itertools.islice(todo, WINDOW * n))
        while pending:
            rows = pending.popleft().result()
            nxt = next(todo, None)
            if nxt is not None:
                pending.append(pool.submit(run_chunk, spec, nxt, ref))
            write_part(out_dir, rows, tag)
            yield [r["status"] for r in rows]

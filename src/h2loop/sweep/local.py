"""The local backend: chunks run in a small thread pool (JAX releases the GIL while a compiled batch runs, so
two chunks keep both cores busy); each finished chunk is written before the next result is reported.

Every chunk is submitted at once: the first calls to compile the batch wait for one compilation (JAX compiles a
function once for concurrent callers) and then share it. Running the first chunk alone instead left a core idle
for a whole chunk (the chain's buffer sweep: 10 chunks of 50 one-hour rides took 6 rounds instead of 5).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

from ..run import prepare
from .dataset import write_part
from .designs import sweep_fingerprint
from .runner import run_chunk

__all__ = ["run_local"]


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
    with ThreadPoolExecutor(max_workers=n) as pool:
        pending = [pool.submit(run_chunk, spec, chunk, ref) for chunk in chunks]
        for fut in pending:
            rows = fut.result()
            write_part(out_dir, rows, tag)
            yield [r["status"] for r in rows]

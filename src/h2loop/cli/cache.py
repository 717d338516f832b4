"""JAX's persistent compilation cache for the command-line tool.

A second ``h2loop run`` of the same system loads its compiled loop from disk instead of compiling again. The
folder is ``$H2LOOP_CACHE_DIR`` or ``~/.cache/h2loop/jax``; ``H2LOOP_CACHE_DIR=off`` disables it.
"""

from __future__ import annotations

import os
from pathlib import Path


def enable_compilation_cache() -> str | None:
    """Point JAX's persistent compilation cache at h2loop's cache folder; return the folder (or None)."""
    import jax

    folder = os.environ.get("H2LOOP_CACHE_DIR", str(Path.home() / ".cache" / "h2loop" / "jax"))
    if folder.lower() == "off":
        return None
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    jax.config.update("jax_compilation_cache_dir", folder)
    # programs that compile in under 0.05 s (eager operations, 5-15 ms) are cheaper to compile than to look up;
    # a small run's loop (0.13-0.17 s) is not: from the cache it takes 0.015 s (with 0.2 s here it was compiled
    # in every run: python benchmarks/bench_startup.py 1.25-1.31x wall against 1.05-1.14x)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.05)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    return folder

"""Options h2loop passes to XLA when it compiles a simulation (``jax.jit(..., compiler_options=...)``).

``xla_cpu_use_fusion_emitters = False`` selects XLA's classic CPU kernel emitter for the engine's loops. Their
kernels are small scalar computations run thousands of times, and with the classic emitter they compile in
about half the time and run as fast or faster (the 120 s bicycle scenario, ``python -m benchmarks.bench_bicycle``:
compile 0.8 s instead of 1.8 s, run 40 ms instead of 50-60 ms). Other backends ignore the option.
"""

from __future__ import annotations

__all__ = ["ENGINE_COMPILER_OPTIONS"]

ENGINE_COMPILER_OPTIONS = {"xla_cpu_use_fusion_emitters": False}
"""Compiler options of the simulation engine's jit-compiled functions."""

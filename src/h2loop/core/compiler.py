"""Options h2loop passes to XLA when it compiles a simulation (``jax.jit(..., compiler_options=...)``).

``xla_cpu_use_fusion_emitters = False`` selects XLA's classic CPU kernel emitter for the engine's loops. Their
kernels are small computations run thousands of times; with the classic emitter they compile in about half the
time and run faster (the bicycle's RK4 loop, ``python -m benchmarks.bench_rhs``: the newer emitter takes 1.1×
as long for a single run, 1.7× for a batch of 1000 designs). Other backends ignore the option.
"""

from __future__ import annotations

__all__ = ["ENGINE_COMPILER_OPTIONS"]

ENGINE_COMPILER_OPTIONS = {"xla_cpu_use_fusion_emitters": False}
"""Compiler options of the simulation engine's jit-compiled functions."""

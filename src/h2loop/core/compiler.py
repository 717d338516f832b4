"""Options h2loop passes to XLA when it compiles a simulation (``jax.jit(..., compiler_options=...)``).

``xla_cpu_use_fusion_emitters = False`` selects XLA's classic CPU kernel emitter for the engine's single-run
loops: their kernels are small scalar computations run thousands of times, which the classic emitter compiles in
less time and runs at least as fast (the bicycle's RK4 loop, ``python -m benchmarks.bench_rhs``: the newer
emitter took 0.97× and 1.37× as long in two runs). Batched loops take the newer emitter
(:data:`BATCH_COMPILER_OPTIONS`). Other backends ignore the option.
"""

from __future__ import annotations

__all__ = ["BATCH_COMPILER_OPTIONS", "ENGINE_COMPILER_OPTIONS"]

ENGINE_COMPILER_OPTIONS = {"xla_cpu_use_fusion_emitters": False}
"""Compiler options of the simulation engine's jit-compiled functions."""

BATCH_COMPILER_OPTIONS = {"xla_cpu_use_fusion_emitters": True}
"""Compiler options of the engine's batched loops (``batch``, ``batch_reduce``). Over a batch the kernels are
vectors of designs, and with the vectorisable ``log``/``cos`` of :mod:`h2loop.core.fastmath` XLA's newer fusion
emitter runs the bicycle's RK4 loop 2.5× faster than the classic one (1000 designs: 58 against 146 ns per
design-step, ``python -m benchmarks.bench_rhs``)."""

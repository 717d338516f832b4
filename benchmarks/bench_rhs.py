"""What each engine choice is worth: the bicycle's RK4 loop compiled in variants and timed side by side.

The loop is the engine's own ``rk4_advance`` (10 steps of 1 ms per 10 ms tick) under ``lax.scan``, with the
converter ratio held at 0.5 and the spec's grade staircase, so only the right-hand side's cost differs:

- single run, 120 s: invariants packed into one vector (``sim/hoist.py``, the engine's choice) against left
  to XLA's own hoisting, each with XLA's classic CPU emitter (the engine's for single runs) and the newer one;
- batch of the spec's 1000 designs (40 × 25 cells × pressure), 12 s: ``log``/``cos`` in their vector form
  (``core/fastmath.py``, the engine's choice for batches) against the C library, both emitters (the newer
  one is the engine's for batches, ``core/compiler.py``).

All variants are compiled first, then run in turn ``--repeat`` times (best kept), so machine noise hits them
alike. Ratios are against the engine's choice in the same process.

Run: ``python -m benchmarks.bench_rhs [--repeat 5]``.
"""

from __future__ import annotations

import itertools
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np

from h2loop import params
from h2loop.core import fastmath
from h2loop.core.compiler import BATCH_COMPILER_OPTIONS, ENGINE_COMPILER_OPTIONS
from h2loop.sim.rk4 import rk4_advance
from h2loop.systems import bicycle as bike

from .bench_bicycle import sweep_params
from .common import print_table, record

TICK, STEPS = 0.01, 10


def _loop(plant, n_ticks, pack, vector, batched, emitters):
    advance = rk4_advance(plant, STEPS, pack_invariants=pack)

    def one(p):
        def tick(x, n):
            u = jnp.stack([0.5 + 0.0 * n, jnp.where(n >= 4000, 0.017, 0.0) + jnp.where(n >= 8000, 0.009, 0.0)])
            x1, _ = advance(n * TICK, TICK, x, u, p)
            return x1, x1[0]

        return jax.lax.scan(tick, jnp.zeros(len(plant.states)), jnp.arange(n_ticks))

    def run(p):
        with fastmath.vector_math(vector):
            return jax.vmap(one)(p) if batched else one(p)

    return jax.jit(run, compiler_options={"xla_cpu_use_fusion_emitters": emitters})


SINGLE_EMITTER = ENGINE_COMPILER_OPTIONS["xla_cpu_use_fusion_emitters"]  # the engine's choices
BATCH_EMITTER = BATCH_COMPILER_OPTIONS["xla_cpu_use_fusion_emitters"]


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    repeat = int(argv[argv.index("--repeat") + 1]) if "--repeat" in argv else 5
    system = bike.build(params.load("hung2020"))
    plant = system.plant
    p1 = jax.tree_util.tree_map(lambda a: jnp.asarray(a, dtype=float), plant.params)
    pb = sweep_params(system)
    cases = []  # (workload, implementation, args, fn, engine's choice?, design-steps)
    for pack, emit in itertools.product((True, False), (False, True)):
        impl = f"{'packed' if pack else 'XLA-hoisted'} invariants, {'new' if emit else 'classic'} emitter"
        cases.append(("RK4 loop, single run, 120 s", impl, p1, _loop(plant, 12_000, pack, False, False, emit),
                      pack and emit == SINGLE_EMITTER, 120_000))
    for vector, emit in itertools.product((True, False), (False, True)):
        impl = f"{'vector' if vector else 'C-library'} log/cos, {'new' if emit else 'classic'} emitter"
        cases.append(("RK4 loop, 1000 designs, 12 s", impl, pb, _loop(plant, 1_200, False, vector, True, emit),
                      vector and emit == BATCH_EMITTER, 1000 * 12_000))
    compiled, compile_s = [], []
    for _, _, args, fn, _, _ in cases:
        t0 = time.perf_counter()
        compiled.append(fn.lower(args).compile())
        compile_s.append(time.perf_counter() - t0)
    best = [float("inf")] * len(cases)
    finals = [None] * len(cases)
    for _ in range(repeat):
        for i, (_, _, args, _, _, _) in enumerate(cases):
            t0 = time.perf_counter()
            out = jax.block_until_ready(compiled[i](args))
            best[i] = min(best[i], time.perf_counter() - t0)
            finals[i] = np.asarray(out[0])
    recs = []
    for i, (work, impl, _, _, chosen, steps) in enumerate(cases):
        ref = next(j for j, c in enumerate(cases) if c[0] == work and c[4])
        np.testing.assert_allclose(finals[i], finals[ref], rtol=1e-12, atol=1e-12)  # same numbers
        recs.append(record(work, impl, best[i], compile_s[i], ns_per_design_step=1e9 * best[i] / steps,
                           ratio_to_engine_choice=best[i] / best[ref], engine_choice=chosen))
    print_table(recs)
    for r in recs:
        mark = "  <- engine" if r["engine_choice"] else ""
        print(f"{r['workload']:30s} {r['implementation']:42s} {r['ns_per_design_step']:7.1f} ns/design-step "
              f"x{r['ratio_to_engine_choice']:.2f}{mark}")
    return recs


if __name__ == "__main__":
    main()

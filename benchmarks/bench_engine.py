"""Cost of the engine itself: µs per RK4 step of a 4-state nonlinear plant, single run and batch of 1,000.

Workload: two masses on cubic springs (4 states), 10 ms ticks, RK4 at 1 ms, 10 s (10,000 RK4 steps), logging
every 100 ms. The single run is timed after compile (compile time reported apart); the batch vmaps 1,000
spring constants. Baseline in the same process: the same RK4 loop written in plain numpy.

Run: ``python -m benchmarks.bench_engine``.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

import h2loop
from h2loop.core import AbstractPlant, Scenario, SolverOptions, variables

from .common import print_table, record, timed


class TwoMass(AbstractPlant):
    """m x1'' = -k x1 - k3 x1³ + k (x2 - x1) - c x1' + F;  m x2'' = -k (x2 - x1) - c x2'."""

    params: dict
    states: tuple = variables(("x1", "m"), ("v1", "m/s"), ("x2", "m"), ("v2", "m/s"))
    inputs: tuple = variables(("force", "N"))
    outputs: tuple = variables(("spring energy", "J"))

    def f(self, t, x, u, p):
        x1, v1, x2, v2 = x
        a1 = (-p["k"] * x1 - p["k3"] * x1**3 + p["k"] * (x2 - x1) - p["c"] * v1 + u[0]) / p["m"]
        a2 = (-p["k"] * (x2 - x1) - p["c"] * v2) / p["m"]
        return jnp.stack([v1, a1, v2, a2])

    def g(self, t, x, u, p):
        return jnp.stack([0.5 * p["k"] * (x[0] ** 2 + (x[2] - x[0]) ** 2)])

    def initial_state(self, p):
        return jnp.array([0.1, 0.0, -0.05, 0.0])


P = {"k": 4.0, "k3": 1.0, "c": 0.05, "m": 1.0}
SC = Scenario(10.0, {"force": 0.1}, tick=0.01, solver=SolverOptions("rk4", step=1e-3), log_interval=0.1)
STEPS = 10_000


def numpy_rk4():
    """The same loop in plain numpy (baseline)."""
    def f(x):
        x1, v1, x2, v2 = x
        a1 = (-4.0 * x1 - x1**3 + 4.0 * (x2 - x1) - 0.05 * v1 + 0.1)
        return np.array([v1, a1, v2, -4.0 * (x2 - x1) - 0.05 * v2])

    x, h = np.array([0.1, 0.0, -0.05, 0.0]), 1e-3
    for _ in range(STEPS):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def main(n_batch: int = 1000):
    plant = TwoMass(P)
    first, best, tr = timed(lambda: h2loop.simulate(plant, None, SC), repeat=5)
    recs = [record("engine: 4-state RK4, 10k steps", "h2loop simulate", best, first - best,
                   us_per_step=1e6 * best / STEPS)]
    ks = np.linspace(2.0, 6.0, n_batch)
    bp = h2loop.sim.stack([dict(P, k=k) for k in ks])
    first_b, best_b, _ = timed(lambda: h2loop.batch(plant, None, SC, plant_params=bp), repeat=2)
    recs.append(record(f"engine: 4-state RK4, 10k steps x {n_batch}", "h2loop batch (vmap)", best_b,
                       first_b - best_b, designs=n_batch, us_per_design_step=1e6 * best_b / (STEPS * n_batch)))
    _, best_np, x_np = timed(numpy_rk4, repeat=1)
    np.testing.assert_allclose(x_np, [tr["x1"][-1], tr["v1"][-1], tr["x2"][-1], tr["v2"][-1]], rtol=1e-9)
    recs.append(record("engine: 4-state RK4, 10k steps", "numpy loop (baseline)", best_np,
                       us_per_step=1e6 * best_np / STEPS))
    print_table(recs)
    print(f"single run: {recs[0]['us_per_step']:.3f} µs per RK4 step (compile {recs[0]['compile_s']:.2f} s); "
          f"batch of {n_batch}: {recs[1]['us_per_design_step'] * 1e3:.2f} ns per design-step; "
          f"numpy baseline {recs[2]['us_per_step']:.1f} µs per step "
          f"({recs[2]['wall_s'] / recs[0]['wall_s']:.0f}x slower)")
    return recs


if __name__ == "__main__":
    main()

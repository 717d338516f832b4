"""The ethanol steam reformer (parameter set garcia2012): steady state and the structure-1 closed loop.

Workloads (issue 5):

- steady state by node marching at the nominal inputs (N = 15, 285 states): compile time apart from the
  best of 20 later calls; target <= 50 ms;
- structure 1 (F_E -> F_H2, F_W -> F_CO) under the Table 3 PI gains over 15,000 s with 1 s ticks, the
  Fig. 1 set-point scenario (+10 % CO at 50 s, +10 % H2 at 400 s): h2loop ``simulate`` with the block ROS3
  solver (``"rosenbrock"``, rtol 1e-6, atol 1e-10), compile time (first call minus a later one) apart from
  run time;
- baseline in the same process: scipy ``solve_ivp(method="BDF", jac_sparsity=...)`` on the same closed loop
  (same ticks: restarted on every 1 s interval with the inputs held, the same PI law in Python, same rtol and
  atol). Its right-hand side is the same model, jax-compiled (``jax.jit(plant.f)`` called from scipy with
  numpy arrays: ~20 µs per call, faster than a numpy transcription); the sparsity is the plant's declared
  node-block pattern. Both runs' final outputs are compared.

Run: ``python -m benchmarks.bench_reformer [--horizon 15000] [--no-scipy]``.
"""

from __future__ import annotations

import sys
import time

import jax
import jax.numpy as jnp
import numpy as np
from scipy.integrate import solve_ivp
from scipy.sparse import lil_matrix

import h2loop  # noqa: F401
from h2loop import params
from h2loop.core import Scenario, SolverOptions
from h2loop.models.reformer import march
from h2loop.sim import simulate
from h2loop.systems import reformer as ref

from .common import print_table, record, timed

RTOL, ATOL = 1e-6, 1e-10


def _sparsity(plant):
    sizes, far = plant.block_structure()
    off = np.concatenate([[0], np.cumsum(sizes)])
    S = lil_matrix((off[-1], off[-1]), dtype=bool)
    for b in range(len(sizes)):
        for c in (b, b - 1, far[b]):
            if c >= 0:
                S[off[b] : off[b + 1], off[c] : off[c + 1]] = True
    return S.tocsr()


def scipy_closed_loop(system, horizon):
    """The structure-1 loop with scipy BDF between 1 s ticks; returns (F_H2, F_CO, F_E, F_W) at the end."""
    plant, ctrl = system.plant, system.controllers[0]
    p = plant.params
    f = jax.jit(lambda x, u: plant.f(0.0, x, u, p))
    g = jax.jit(lambda x, u: plant.g(0.0, x, u, p))
    cp = {k: np.stack([np.asarray(ctrl.params[f"loop{i + 1}"][k]) for i in range(len(ctrl.outputs))])
          for k in ("kp", "ki", "u0", "u_min", "u_max")}
    S = _sparsity(plant)
    x = np.asarray(plant.initial_state(p))
    u = np.asarray(plant.nominal_inputs(p)).copy()
    idx = [plant.input_index(v.name) for v in ctrl.outputs]
    I = np.zeros(2)
    ts = ctrl.sample_time
    n = int(round(horizon / ts))
    sig = system.signals
    for k in range(n + 1):
        t = k * ts
        y = np.asarray(g(x, u))
        r = np.array([float(sig[ref.REFERENCES[0]](t)), float(sig[ref.REFERENCES[1]](t))])
        e = r - y[:2]
        v = cp["u0"] + cp["kp"] * e + cp["ki"] * I
        uc = np.clip(v, cp["u_min"], cp["u_max"])
        wind = ((v > cp["u_max"]) & (e * cp["ki"] > 0)) | ((v < cp["u_min"]) & (e * cp["ki"] < 0))
        I = np.where(wind, I, I + ts * e)
        u[idx] = uc
        if k == n:
            break
        uu = jnp.asarray(u)
        sol = solve_ivp(
            lambda _t, z, uu=uu: np.asarray(f(z, uu)),
            (t, t + ts),
            x,
            method="BDF",
            rtol=RTOL,
            atol=ATOL,
            jac_sparsity=S,
        )
        if not sol.success:
            raise RuntimeError(f"scipy BDF failed at t = {t}: {sol.message}")
        x = sol.y[:, -1]
    return np.array([y[0], y[1], u[0], u[1]])


def main(horizon: float = 15000.0, with_scipy: bool = True):
    ps = params.load("garcia2012")
    system = ref.build(ps)
    plant = system.plant
    p = plant.params
    recs = []

    ss = jax.jit(lambda u: march(u, p, plant.nodes)[0])
    first, best, _ = timed(lambda: ss(plant.nominal_inputs(p) * 1.001).block_until_ready(), repeat=20)
    recs.append(record("reformer steady state (N=15, 285 states)", "h2loop march (jit)", best, first - best))

    sc = Scenario(horizon, dict(system.signals), solver=SolverOptions("rosenbrock", rtol=RTOL, atol=ATOL))
    first, best, tr = timed(lambda: simulate(plant, system.controllers, sc), repeat=1)
    ours = np.array(
        [tr["F_H2 [mol/s]"][-1], tr["F_CO [mol/s]"][-1], tr["F_E [mol/s]"][-1], tr["F_W [mol/s]"][-1]]
    )
    wl = f"reformer S1 closed loop {horizon:g} s, 1 s ticks"
    recs.append(record(wl, "h2loop rosenbrock (block)", best, first - best))
    if with_scipy:
        t0 = time.perf_counter()
        theirs = scipy_closed_loop(system, horizon)
        wall = time.perf_counter() - t0
        recs.append(
            record(
                wl,
                "scipy BDF + jac_sparsity",
                wall,
                None,
                speedup_h2loop=wall / best,
                max_rel_diff=float(np.max(np.abs(ours / theirs - 1))),
            )
        )
    print_table(recs)
    if with_scipy:
        print(
            f"h2loop / scipy speed-up: {recs[-1]['speedup_h2loop']:.2f}x; final outputs and moves agree to "
            f"{recs[-1]['max_rel_diff']:.2e} relative"
        )
    return recs


if __name__ == "__main__":
    args = sys.argv[1:]
    h = float(args[args.index("--horizon") + 1]) if "--horizon" in args else 15000.0
    main(h, "--no-scipy" not in args)

"""The ethanol steam reformer (parameter set garcia2012): steady state, the open loop and the structure-1 loop.

Workloads (issues 5 and 15):

- steady state by node marching at the nominal inputs (N = 15, 285 states): compile time apart from the
  best of 20 later calls; target <= 50 ms;
- open loop, +10 % ethanol feed step at t = 0, 1000 s logged every 1 s (1 s ticks): h2loop ``simulate`` with
  the Rosenbrock-W ``ROS34PW2`` (rtol 1e-6, atol 1e-10; Jacobian kept over steps and ticks), with ``ROS3``
  carrying its state across ticks, and with ``ROS3`` restarted at every tick (``carry=False``); baselines
  SUNDIALS CVODE (scikit-sundae, BDF, sparse SuperLU_MT) and scipy ``solve_ivp(method="BDF")``, each one call
  over the 1001 output times; target h2loop (the first row) <= 1.0x CVODE and <= 0.2x scipy, compile <= 2 s;
- structure 1 (F_E -> F_H2, F_W -> F_CO) under the Table 3 PI gains with 1 s ticks, the Fig. 1 set-point
  scenario (+10 % CO at 50 s, +10 % H2 at 400 s): h2loop ``simulate`` (ROS34PW2, ROS3) against the same PI law
  in Python around scipy BDF (restarted every tick, first step carried) and CVODE (stopped at every tick).

The baselines' settings (:mod:`.reformer_baselines`): the JAX-compiled right-hand side and exact sparse
Jacobian, the AD sparsity pattern, same tolerances. Their model compilation is done before timing; h2loop's
compile time is the first call minus a later one. Each h2loop row is the best of 3 runs, each baseline of 2;
``wall_s`` is elapsed time, ``cpu_s`` the process's CPU time of the same best run (steadier on a loaded
machine; all of these run on one thread).

Run: ``python -m benchmarks.bench_reformer [--horizon 1000] [--no-baselines]``.
"""

from __future__ import annotations

import sys
import time

import jax
import numpy as np

import h2loop  # noqa: F401
from h2loop import params
from h2loop.core import Scenario, Step
from h2loop.models.reformer import march
from h2loop.sim import simulate
from h2loop.sim.solvers import ROS3, ROS34PW2
from h2loop.systems import reformer as ref

from .common import print_table, record
from .reformer_baselines import JaxModel, closed_loop, cvode_open_loop, scipy_open_loop

RTOL, ATOL = 1e-6, 1e-10
OPEN = "reformer open loop +10% F_E, 1000 s, 1 s ticks"


def _best(fn, repeat=2):
    """``(wall_s, cpu_s, result)`` of the fastest of ``repeat`` calls."""
    best, out = (float("inf"), float("inf")), None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        best = min(best, (time.perf_counter() - t0, time.process_time() - c0))
    return *best, out


def _timed(fn, repeat=3):
    """``(compile_s, wall_s, cpu_s, result)``: the first call minus the best of ``repeat`` later ones."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    wall, cpu, out = _best(fn, repeat)
    return first - wall, wall, cpu, out


OURS = (("h2loop ROS34PW2 (Jacobian kept)", ROS34PW2(RTOL, ATOL)), ("h2loop ROS3 (state carried)", ROS3(RTOL, ATOL)),
        ("h2loop ROS3 (restarted)", ROS3(RTOL, ATOL, carry=False)))


def open_loop(plant, model, recs, with_baselines):
    p = plant.params
    u = np.asarray(plant.nominal_inputs(p)) * np.array([1.1, 1, 1, 1, 1, 1])
    sig = {v.name: float(u[i]) for i, v in enumerate(plant.inputs)}
    sig["F_E"] = Step(0.0, float(plant.nominal_inputs(p)[0]), float(u[0]))
    cols = [v.label for v in plant.states]
    ours, first = [], len(recs)
    for label, solver in OURS:
        sc = Scenario(1000.0, sig, solver=solver, tick=1.0)
        comp, wall, cpu, tr = _timed(lambda sc=sc: simulate(plant, None, sc))
        ours.append(np.stack([tr[c] for c in cols], axis=1))
        recs.append(record(OPEN, label, wall, comp, cpu_s=cpu))
    x0, t_out = np.asarray(plant.initial_state(p)), np.arange(1001.0)
    for r, xs in zip(recs[first + 1:], ours[1:], strict=True):
        r["max_rel_diff_first"] = float(np.max(np.abs(xs - ours[0]) / (np.abs(ours[0]) + ATOL / RTOL)))
    if not with_baselines:
        return
    h2 = recs[first]
    for label, fn in (("SUNDIALS CVODE (sparse)", cvode_open_loop), ("scipy BDF (sparse jac)", scipy_open_loop)):
        wall, cpu, ys = _best(lambda fn=fn: fn(model, x0, u, t_out, RTOL, ATOL))
        rel = np.max(np.abs(ys - ours[0]) / (np.abs(ys) + ATOL / RTOL))
        recs.append(record(OPEN, label, wall, None, cpu_s=cpu, h2loop_ratio=h2["wall_s"] / wall,
                           h2loop_cpu_ratio=h2["cpu_s"] / cpu, max_rel_diff=float(rel)))


def closed(system, model, horizon, recs, with_baselines):
    plant = system.plant
    wl = f"reformer S1 closed loop {horizon:g} s, 1 s ticks"
    first = len(recs)
    for label, solver in OURS[:2]:
        sc = Scenario(horizon, dict(system.signals), solver=solver)
        comp, wall, cpu, tr = _timed(lambda sc=sc: simulate(plant, system.controllers, sc), repeat=2)
        recs.append(record(wl, label, wall, comp, cpu_s=cpu))
        if len(recs) == first + 1:
            ours = np.array([tr[k][-1] for k in ("F_H2 [mol/s]", "F_CO [mol/s]", "F_E [mol/s]", "F_W [mol/s]")])
    if not with_baselines:
        return
    h2 = recs[first]
    for label, backend in (("SUNDIALS CVODE (tstop)", "cvode"), ("scipy BDF (first step carried)", "scipy")):
        wall, cpu, theirs = _best(lambda b=backend: closed_loop(model, system, horizon, RTOL, ATOL, b), repeat=1)
        recs.append(record(wl, label, wall, None, cpu_s=cpu, h2loop_ratio=h2["wall_s"] / wall,
                           h2loop_cpu_ratio=h2["cpu_s"] / cpu, max_rel_diff=float(np.max(np.abs(ours / theirs - 1)))))


def main(horizon: float = 1000.0, with_baselines: bool = True):
    system = ref.build(params.load("garcia2012"))
    plant = system.plant
    p = plant.params
    recs = []
    ss = jax.jit(lambda u: march(u, p, plant.nodes)[0])
    comp, wall, cpu, _ = _timed(lambda: ss(plant.nominal_inputs(p) * 1.001).block_until_ready(), repeat=20)
    recs.append(record("reformer steady state (N=15, 285 states)", "h2loop march (jit)", wall, comp, cpu_s=cpu))
    model = JaxModel(plant) if with_baselines else None
    open_loop(plant, model, recs, with_baselines)
    closed(system, model, horizon, recs, with_baselines)
    print_table(recs)
    for r in recs:
        if "h2loop_ratio" in r:
            print(f"{r['workload']}: h2loop / {r['implementation']} = {r['h2loop_ratio']:.2f}x wall, "
                  f"{r['h2loop_cpu_ratio']:.2f}x CPU (max relative difference {r['max_rel_diff']:.1e})")
    return recs


if __name__ == "__main__":
    args = sys.argv[1:]
    h = float(args[args.index("--horizon") + 1]) if "--horizon" in args else 1000.0
    main(h, "--no-baselines" not in args)

"""The ethanol steam reformer (parameter set garcia2012): steady state, the open loop and the structure-1 loop.

Workloads (issues 5 and 15):

- steady state by node marching at the nominal inputs (N = 15, 285 states): compile time apart from the
  best of 20 later calls; target <= 50 ms;
- open loop, +10 % ethanol feed step at t = 0, 1000 s logged every 1 s (1 s ticks): h2loop ``simulate`` with
  the Rosenbrock-W ``ROS34PW2`` (rtol 1e-6, atol 1e-10; Jacobian kept over steps and ticks), with ``ROS3``
  carrying its state across ticks, and with ``ROS3`` restarted at every tick (``carry=False``); baselines
  SUNDIALS CVODE (scikit-sundae, BDF, with the sparse SuperLU_MT solver and with the banded solver, the faster
  of the two here) and scipy ``solve_ivp(method="BDF")`` given the exact sparse Jacobian (its strongest
  setting) and given ``jac_sparsity`` (its finite differences over the AD pattern), each one call over the 1001
  output times; target h2loop (the first row) <= 1.0x CVODE and <= 0.2x scipy BDF + ``jac_sparsity``, compile
  <= 2 s; a last h2loop row takes ROS34PW2 with the exact (AD) Jacobian (the compile time its default
  differences save);
- structure 1 (F_E -> F_H2, F_W -> F_CO) under the Table 3 PI gains with 1 s ticks, the Fig. 1 set-point
  scenario (+10 % CO at 50 s, +10 % H2 at 400 s): h2loop ``simulate`` (ROS34PW2, ROS3) against the same PI law
  in Python around scipy BDF (restarted every tick, first step carried) and CVODE (sparse and banded, one
  instance stopped at every tick).

The baselines' settings (:mod:`.reformer_baselines`): the JAX-compiled right-hand side and exact sparse
Jacobian, the AD sparsity pattern, same tolerances. Their model compilation is done before timing; h2loop's
compile time is the first call minus the fastest later one. The rows run in alternation (every row once per
round, ``--rounds`` rounds; the closed loop's sparse CVODE and scipy rows once, they take seconds) and each keeps
its fastest call; ``wall_s`` is elapsed time, ``cpu_s`` the process's CPU time of the same call (steadier on a
loaded machine; all of these run on one thread).

Run: ``python -m benchmarks.bench_reformer [--horizon 1000] [--rounds 3] [--no-baselines] [--open-only]
[--jacobian-only differences|exact]``.
"""

from __future__ import annotations

import argparse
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


def _alternate(rows, rounds):
    """Time ``rows`` (``(label, fn, most_runs)``) in alternation: each round calls every row once (a row at most
    ``most_runs`` times in all); returns ``{label: (wall_s, cpu_s, result)}`` of each row's fastest call."""
    best = {}
    for r in range(rounds):
        for label, fn, most in rows:
            if r >= most:
                continue
            t0, c0 = time.perf_counter(), time.process_time()
            out = fn()
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            if label not in best or (wall, cpu) < best[label][:2]:
                best[label] = (wall, cpu, out)
    return best


def _first(fn):
    """Seconds of the first call of ``fn`` (compilation and one run)."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


OURS = (("h2loop ROS34PW2 (Jacobian kept)", ROS34PW2(RTOL, ATOL)), ("h2loop ROS3 (state carried)", ROS3(RTOL, ATOL)),
        ("h2loop ROS3 (restarted)", ROS3(RTOL, ATOL, carry=False)),
        ("h2loop ROS34PW2 (exact Jacobian)", ROS34PW2(RTOL, ATOL, jacobian="exact")))
"""h2loop's rows: the first is the default solver the targets are for; the closed loop takes the first two; the last
is ROS34PW2 with its W by AD instead of differences (the compile time that the differences save)."""


def _ratios(recs, first, ours, theirs, rel):
    """Records of the baselines in ``theirs`` (label -> (wall, cpu, result)) with h2loop's first row's ratios."""
    h2 = recs[first]
    for label, (wall, cpu, out) in theirs.items():
        recs.append(record(h2["workload"], label, wall, None, cpu_s=cpu, h2loop_ratio=h2["wall_s"] / wall,
                           h2loop_cpu_ratio=h2["cpu_s"] / cpu, max_rel_diff=float(rel(out, ours))))


def open_loop(plant, model, recs, with_baselines, rounds, ours_rows=OURS):
    p = plant.params
    u = np.asarray(plant.nominal_inputs(p)) * np.array([1.1, 1, 1, 1, 1, 1])
    sig = {v.name: float(u[i]) for i, v in enumerate(plant.inputs)}
    sig["F_E"] = Step(0.0, float(plant.nominal_inputs(p)[0]), float(u[0]))
    cols = [v.label for v in plant.states]
    x0, t_out = np.asarray(plant.initial_state(p)), np.arange(1001.0)

    def ours(solver):
        tr = simulate(plant, None, Scenario(1000.0, sig, solver=solver, tick=1.0))
        return np.stack([tr[c] for c in cols], axis=1)

    rows = [(label, lambda s=s: ours(s), rounds) for label, s in ours_rows]
    firsts = {label: _first(fn) for label, fn, _ in rows}
    base = [("SUNDIALS CVODE (sparse)", lambda: cvode_open_loop(model, x0, u, t_out, RTOL, ATOL, "sparse"), rounds),
            ("SUNDIALS CVODE (band)", lambda: cvode_open_loop(model, x0, u, t_out, RTOL, ATOL, "band"), rounds),
            ("scipy BDF (exact sparse jac)", lambda: scipy_open_loop(model, x0, u, t_out, RTOL, ATOL), rounds),
            ("scipy BDF (jac_sparsity)", lambda: scipy_open_loop(model, x0, u, t_out, RTOL, ATOL, "sparsity"), rounds)]
    best = _alternate(rows + (base if with_baselines else []), rounds)
    first = len(recs)
    ref_x = best[ours_rows[0][0]][2]
    for label, _, _ in rows:
        wall, cpu, xs = best[label]
        rel = float(np.max(np.abs(xs - ref_x) / (np.abs(ref_x) + ATOL / RTOL)))
        recs.append(record(OPEN, label, wall, firsts[label] - wall, cpu_s=cpu, max_rel_diff_first=rel))
    if with_baselines:
        _ratios(recs, first, ref_x, {k: best[k] for k, _, _ in base},
                lambda ys, xs: np.max(np.abs(ys - xs) / (np.abs(ys) + ATOL / RTOL)))


def closed(system, model, horizon, recs, with_baselines, rounds):
    plant = system.plant
    wl = f"reformer S1 closed loop {horizon:g} s, 1 s ticks"
    keys = ("F_H2 [mol/s]", "F_CO [mol/s]", "F_E [mol/s]", "F_W [mol/s]")

    def ours(solver):
        tr = simulate(plant, system.controllers, Scenario(horizon, dict(system.signals), solver=solver))
        return np.array([tr[k][-1] for k in keys])

    rows = [(label, lambda s=s: ours(s), rounds) for label, s in OURS[:2]]
    firsts = {label: _first(fn) for label, fn, _ in rows}
    base = [("SUNDIALS CVODE (sparse, tstop)", "cvode", 1), ("SUNDIALS CVODE (band, tstop)", "cvode-band", rounds),
            ("scipy BDF (first step carried)", "scipy", 1)]
    base = [(label, lambda b=b: closed_loop(model, system, horizon, RTOL, ATOL, b), n) for label, b, n in base]
    best = _alternate(rows + (base if with_baselines else []), rounds)
    first = len(recs)
    for label, _, _ in rows:
        wall, cpu, _ = best[label]
        recs.append(record(wl, label, wall, firsts[label] - wall, cpu_s=cpu))
    if with_baselines:
        _ratios(recs, first, best[rows[0][0]][2], {k: best[k] for k, _, _ in base},
                lambda theirs, mine: np.max(np.abs(mine / theirs - 1)))


def main(horizon: float = 1000.0, with_baselines: bool = True, rounds: int = 3, closed_loop_too: bool = True,
         jacobian_only: str | None = None):
    """``jacobian_only``: time only ROS34PW2 with that Jacobian on the open loop (no baselines, no closed loop), so
    that two fresh processes compare the compile times of the two Jacobians without sharing JAX's caches."""
    if jacobian_only is not None:
        with_baselines, closed_loop_too = False, False
    system = ref.build(params.load("garcia2012"))
    plant = system.plant
    p = plant.params
    recs = []
    ss = jax.jit(lambda u: march(u, p, plant.nodes)[0])
    run_ss = lambda: ss(plant.nominal_inputs(p) * 1.001).block_until_ready()  # noqa: E731
    first = _first(run_ss)
    wall, cpu, _ = _alternate([("march", run_ss, 20)], 20)["march"]
    recs.append(record("reformer steady state (N=15, 285 states)", "h2loop march (jit)", wall, first - wall,
                       cpu_s=cpu))
    model = JaxModel(plant) if with_baselines else None
    only = ((f"h2loop ROS34PW2 ({jacobian_only} Jacobian)", ROS34PW2(RTOL, ATOL, jacobian=jacobian_only)),)
    open_loop(plant, model, recs, with_baselines, rounds, OURS if jacobian_only is None else only)
    if closed_loop_too:
        closed(system, model, horizon, recs, with_baselines, rounds)
    print_table(recs)
    for r in recs:
        if "h2loop_ratio" in r:
            print(f"{r['workload']}: h2loop / {r['implementation']} = {r['h2loop_ratio']:.2f}x wall, "
                  f"{r['h2loop_cpu_ratio']:.2f}x CPU (max relative difference {r['max_rel_diff']:.1e})")
    return recs


def _args(argv=None):
    ap = argparse.ArgumentParser(prog="python -m benchmarks.bench_reformer", description=__doc__.split("\n")[0])
    ap.add_argument("--horizon", type=float, default=1000.0, help="closed-loop length [s] (default 1000)")
    ap.add_argument("--rounds", type=int, default=3, help="alternated rounds per row (default 3)")
    ap.add_argument("--no-baselines", action="store_true", help="h2loop rows only")
    ap.add_argument("--open-only", action="store_true", help="skip the closed loop")
    ap.add_argument("--jacobian-only", choices=("differences", "exact"),
                    help="time only ROS34PW2 with this Jacobian on the open loop (compare two fresh processes)")
    return ap.parse_args(argv)


if __name__ == "__main__":
    a = _args()
    main(a.horizon, not a.no_baselines, a.rounds, not a.open_only, a.jacobian_only)

"""Fitting (h2loop.fitting): the cost of gradients through the closed loop and of a whole fit.

Workloads (issue: calibration):

- the gradient of a 120 s bicycle run (``scenarios/hung2020_flat.toml``, RK4 at 1 ms, 12,001 logged samples)
  with respect to drag area and rolling coefficient, of the cost ``sum((v - v_ref)^2)`` as the fit's problem
  (:func:`h2loop.fitting.problem.make_problem`, the speed matched at every sample) computes it: forward mode
  (the fit's default, :func:`h2loop.fitting.gradient.dense_jvp`: primal and both tangents in one simulation
  of the plan that logs only the speed); reverse mode (``jax.grad``, ``gradient = "reverse"``) with every tick
  checkpointed (the default of reverse mode) and without; each against the forward run alone in the same
  process, the engine's fastest (packed invariants, every column logged, as ``h2loop.simulate`` runs it; the
  lower of plain ``jax.jit`` and the engine's compiler options; the gradients compiled with those options, as
  the fit compiles its solve), all timed in alternation; compile time apart
  from run time (best of 3 rounds, CPU seconds); target gradient <= 5x the forward run;
- a two-parameter fit of a 60 s ride as a user runs it, ``h2loop fit`` as a process, against ``h2loop run`` of
  the same scenario as a process, both with the compilation cache off (whole process: start-up, compilation,
  work, files; CPU time of the child process, wall time beside it); target <= 40x.

Run: ``python -m benchmarks.bench_fit`` (``--no-reverse`` skips reverse mode, ``--no-process`` the processes).
CPU figures on a shared machine vary by tens of percent; the ratios are the figures to read.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import h2loop  # noqa: F401  (float64)
from h2loop.core.compiler import ENGINE_COMPILER_OPTIONS
from h2loop.fitting.gradient import Gradient, dense_jvp
from h2loop.fitting.problem import make_problem
from h2loop.io.scenario_file import load_scenario
from h2loop.run import prepare
from h2loop.sim.engine import run
from h2loop.sim.plan import make_plan

from .common import print_table, record, timed

ROOT = Path(__file__).resolve().parents[1]
KEYS = ("plant.bike.drag_area", "plant.bike.rolling_coefficient")


def _loop(duration, batched):
    system, scen = prepare(load_scenario(ROOT / "scenarios/hung2020_flat.toml", {"simulation.duration": duration}))
    plan = dataclasses.replace(make_plan(system.plant, system.controllers, scen), batched=batched)
    col = plan.columns.index("speed [m/s]")

    def speed(theta):
        pp, cps = system.values_for(dict(zip(KEYS, theta, strict=True)))
        return run(system.plant, system.controllers, dict(scen.signals), pp, cps, plan)[0][:, col]

    return speed


def timed_cpu(fn, repeat=3):
    """``(first, best, result)`` in CPU seconds of this process (the machine is shared: wall time wanders)."""
    return timed(fn, repeat, clock=time.process_time)


def _problem(gradient, ref):
    """The fit's problem of the 120 s run: its speed matched to ``ref`` at every logged sample, so that the
    cost ``sum(r**2)`` is ``sum((v - ref)**2)``."""
    system, scen = prepare(load_scenario(ROOT / "scenarios/hung2020_flat.toml", {"simulation.duration": 120.0}))
    data = {"time [s]": np.arange(ref.size) * 0.01, "speed [m/s]": np.asarray(ref)}
    free = {KEYS[0]: (0.5, 0.1, 2.0), KEYS[1]: (0.006, 0.001, 0.05)}
    return make_problem(system, scen, free, {"speed [m/s]": 1.0}, data, gradient=gradient)


def gradients(reverse=True, rounds=3):
    """Forward runs vs forward-mode and reverse-mode gradients of the 120 s run's cost, timed in alternation."""
    theta = jnp.asarray([0.5, 0.006])
    ref = jax.jit(_loop(120.0, batched=False))(jnp.asarray([0.45, 0.0075]))
    fwd = _problem(Gradient("forward"), ref)

    def grad_of(prob, mode=None):  # the cost's gradient: forward mode through the fit's own Jacobian rule
        res = prob.residuals if mode is None else dense_jvp(prob.residuals, mode)
        return jax.jit(jax.grad(lambda th: jnp.sum(res(th) ** 2)), compiler_options=ENGINE_COMPILER_OPTIONS)

    runs = {"forward run": jax.jit(_loop(120.0, batched=False)),
            "forward run, engine options": jax.jit(_loop(120.0, batched=False),
                                                   compiler_options=ENGINE_COMPILER_OPTIONS),
            "gradient, forward mode": grad_of(fwd, "fwd")}
    if reverse:
        runs["gradient, reverse, checkpointed"] = grad_of(_problem(Gradient("reverse", checkpoint=True), ref))
        runs["gradient, reverse"] = grad_of(_problem(Gradient("reverse", checkpoint=False), ref))
    first, best, out = {}, {}, {}
    for name, f in runs.items():
        t0 = time.process_time()
        out[name] = np.asarray(jax.block_until_ready(f(theta)))
        first[name] = time.process_time() - t0
    for _ in range(rounds):  # in alternation: the machine's load moves all of them alike
        for name, f in runs.items():
            t0 = time.process_time()
            jax.block_until_ready(f(theta))
            best[name] = min(best.get(name, np.inf), time.process_time() - t0)
    base = min(best["forward run"], best["forward run, engine options"])
    ref_grad = out["gradient, forward mode"]
    for name in [n for n in runs if n.startswith("gradient") and n != "gradient, forward mode"]:
        err = np.max(np.abs(out[name] - ref_grad) / np.abs(ref_grad))
        print(f"{name} agrees with the fit's forward mode to {err:.1e} (relative)")
    return [record("bicycle 120 s: d cost / d (CdA, Cr)", name, best[name], first[name] - best[name], cpu=True,
                   ratio_to_forward=best[name] / base) for name in runs]


def processes():
    """``h2loop fit`` (two parameters, 60 s ride) vs ``h2loop run`` of the same scenario, as processes."""
    import pandas as pd

    speed = jax.jit(_loop(60.0, batched=False))
    v = np.asarray(speed(jnp.asarray([0.45, 0.0075])))[::50]
    t = np.arange(v.size) * 0.5
    env = os.environ | {"H2LOOP_CACHE_DIR": "off"}
    exe = [sys.executable, "-m", "h2loop.cli.main"]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        pd.DataFrame({"time [s]": t, "speed [m/s]": v + 0.02 * np.random.default_rng(1).standard_normal(v.size)}
                     ).to_csv(tmp / "ride.csv", index=False)
        (tmp / "flat.toml").write_text((ROOT / "scenarios/hung2020_flat.toml").read_text().replace(
            "duration = 120.0", "duration = 60.0"))
        (tmp / "fit.toml").write_text('scenario = "flat.toml"\ndata = "ride.csv"\n'
                                      '[free."plant.bike.drag_area"]\nstart = 0.6\n'
                                      '[free."plant.bike.rolling_coefficient"]\nstart = 0.004\n'
                                      '[match."speed [m/s]"]\n')
        walls, cpus = {}, {}
        for name, args in (("h2loop run (process)", ["run", str(tmp / "flat.toml"), "--out", str(tmp / "r")]),
                           ("h2loop fit (process)", ["fit", str(tmp / "fit.toml"), "--out", str(tmp / "f")])):
            t0, c0 = time.perf_counter(), _children_cpu()
            subprocess.run(exe + args, check=True, env=env, cwd=ROOT, capture_output=True)
            walls[name], cpus[name] = time.perf_counter() - t0, _children_cpu() - c0
    base = cpus["h2loop run (process)"]
    return [record("bicycle 60 s ride: 2-parameter fit", k, walls[k], cpu_s=cpus[k], ratio_to_run=cpus[k] / base)
            for k in walls]


def _children_cpu():
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    recs = gradients(reverse="--no-reverse" not in sys.argv)
    if "--no-process" not in sys.argv:
        recs += processes()
    print_table(recs)
    print("(gradient rows: CPU seconds in the wall column; process rows: wall, CPU beside)")
    for r in recs:
        ratio = r.get("ratio_to_forward", r.get("ratio_to_run"))
        cpu = f"  CPU {r['cpu_s']:.1f} s" if "cpu_s" in r else ""
        print(f"{r['implementation']:28s} {ratio:6.1f}x{cpu}")
    return recs


if __name__ == "__main__":
    main()

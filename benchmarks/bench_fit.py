"""Fitting (h2loop.fitting): the cost of gradients through the closed loop and of a whole fit.

Workloads (issue: calibration):

- the gradient of a 120 s bicycle run (``scenarios/hung2020_flat.toml``, RK4 at 1 ms, 12,001 logged samples)
  with respect to drag area and rolling coefficient, of the cost ``sum((v - v_ref)^2)``: forward mode (the
  fit's choice, :func:`h2loop.fitting.problem.dense_jvp`: primal and both tangents in one simulation), on the
  fit's batched plan and on the packed-invariant plan; reverse mode (``jax.grad``) as the engine runs it, and
  with every tick checkpointed (``jax.checkpoint`` around the tick, patched into the engine's scan for this
  measurement only: the reverse pass recomputes each tick instead of storing every RK4 stage); each against
  the forward run alone in the same process, the engine's fastest (packed invariants, as ``h2loop.simulate``
  runs it); compile time apart from run time (best of 3, CPU seconds); target gradient <= 5x the forward run;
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
from h2loop.fitting.problem import dense_jvp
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


def gradients(reverse=True):
    """Forward run vs forward-mode and reverse-mode gradients of the 120 s run's cost."""
    theta = jnp.asarray([0.5, 0.006])
    fwd = jax.jit(_loop(120.0, batched=False))
    ref = fwd(jnp.asarray([0.45, 0.0075]))

    def cost_of(batched):
        speed = _loop(120.0, batched=batched)
        return lambda th: jnp.sum((speed(th) - ref) ** 2)

    def block(f):
        return lambda: jax.block_until_ready(f(theta))

    cost_b, cost_p = cost_of(True), cost_of(False)
    runs = {"forward run": lambda: jax.jit(_loop(120.0, batched=False)),
            "gradient, forward mode": lambda: jax.jit(jax.grad(lambda th: dense_jvp(cost_b)(th))),
            "gradient, forward, packed": lambda: jax.jit(jax.grad(lambda th: dense_jvp(cost_p)(th)))}
    if reverse:
        runs["gradient, reverse mode"] = lambda: jax.jit(jax.grad(cost_b))
        runs["gradient, reverse, checkpointed"] = lambda: _checkpointed(lambda: jax.jit(jax.grad(cost_b)))
    recs, base = [], None
    grads = {}
    for name, make in runs.items():
        first, best, out = timed_cpu(block(make()))
        base = best if base is None else base
        if name != "forward run":
            grads[name] = np.asarray(out)
        recs.append(record("bicycle 120 s: d cost / d (CdA, Cr)", name, best, first - best, cpu=True,
                           ratio_to_forward=best / base))
    ref_grad = grads.pop("gradient, forward mode")
    for name, g in grads.items():
        print(f"{name} agrees with forward mode to {np.max(np.abs(g - ref_grad) / np.abs(ref_grad)):.1e} (relative)")
    return recs


def _checkpointed(make):
    """``make()`` traced with the engine's scan wrapping each tick in ``jax.checkpoint`` (and called through)."""
    from h2loop.sim import engine

    plain = engine._scan

    def scan(tick_fn, carry, plan):
        return plain(jax.checkpoint(tick_fn), carry, plan)

    f = make()

    def call(th):
        engine._scan = scan
        try:
            return f(th)
        finally:
            engine._scan = plain

    return call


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

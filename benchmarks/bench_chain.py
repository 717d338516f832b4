"""The ethanol-to-wheel chain (parameter set ethanol_bicycle): a ride against the pure-hydrogen bicycle's, and the
buffer sweep.

Workloads (issue 12):

- a chain ride on the staircase with PI speed control (tick scheme of chain spec §7, solver ``cosim``), compile
  time (first call minus the best later one) apart from run time; the baseline in the same process is the
  pure-hydrogen bicycle (hung2020, RK4 at 1 ms, the same speed loop and route) over the same simulated time;
  target: the chain costs at most 3× the bicycle;
- the buffer sweep, ``sweeps/ethanol_bicycle_buffer.toml`` (volume × pressure set-point) as a user runs it
  (``run_sweep``, the local backend, chunks on two threads, metrics reduced in the loop), on a reduced grid and
  horizon, run twice (the first compiles); the second gives the sweep rate in design-hours per minute (wall
  and CPU) and the time of the 500-design, 1 h sweep (``--full`` runs that sweep itself, compile included);
  the baseline in the same process is the pure-hydrogen bicycle's sweep (hung2020, PI, RK4 at 1 ms, on the
  same staircase) of as many designs over the same horizon, through ``run_sweep`` as well.

CPU time (``process_time``) is printed beside the wall time: the machine may be shared.
Run: ``python -m benchmarks.bench_chain [--horizon 600] [--designs 40] [--sweep-horizon 120] [--full] [--no-sweep]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from h2loop import params, systems
from h2loop.core import Scenario, SolverOptions
from h2loop.sim import simulate
from h2loop.systems.ethanol_bicycle import staircase

from .common import print_table, record

SWEEP = Path(__file__).resolve().parents[1] / "sweeps" / "ethanol_bicycle_buffer.toml"


def _best(fn, repeat=3):
    """``(first wall, best wall, best CPU)`` of ``fn``."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    wall = cpu = float("inf")
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - w), min(cpu, time.process_time() - c)
    return first, wall, cpu


def rides(horizon: float):
    """The chain ride and the pure-hydrogen bicycle's over ``horizon`` seconds."""
    ps = params.load("ethanol_bicycle")
    chain = systems.build(ps)
    sc = Scenario(horizon, signals=dict(chain.signals), solver=SolverOptions("cosim"), log_interval=1.0)
    c = _best(lambda: simulate(chain.plant, chain.controllers, sc))
    hps = params.load("hung2020").with_overrides({"controller.speed_control": True})
    bike = systems.build(hps)
    sb = Scenario(horizon, signals={"grade": staircase()}, solver=SolverOptions("rk4", 1e-3), log_interval=1.0)
    b = _best(lambda: simulate(bike.plant, bike.controllers, sb))
    return c, b


def _grid(designs: int):
    """A grid of ``designs`` (a multiple of 4: volume x 4 pressure set-points) for the reduced sweep."""
    return {"vary.plant.buffer.volume.start": 0.004, "vary.plant.buffer.volume.stop": 0.02,
            "vary.plant.buffer.volume.num": max(designs // 4, 1),
            "vary.controller.buffer.pressure_setpoint.start": 1.8,
            "vary.controller.buffer.pressure_setpoint.stop": 2.4,
            "vary.controller.buffer.pressure_setpoint.num": 4}


def _timed_sweep(spec):
    """``(report, wall, CPU)`` of ``run_sweep(spec)`` into a fresh folder."""
    from h2loop.sweep.driver import run_sweep

    with tempfile.TemporaryDirectory() as d:
        w, c = time.perf_counter(), time.process_time()
        report = run_sweep(spec, Path(d) / "sweep", progress=False)
        return report, time.perf_counter() - w, time.process_time() - c


def sweep(designs: int, horizon: float, full: bool):
    """``(first, second)`` runs of the buffer sweep (reduced unless ``full``) as ``h2loop sweep`` runs it, each
    ``(report, wall, CPU)``: the first compiles, the second reuses the compiled batch (``full``: one run)."""
    from h2loop.sweep.spec import load_sweep

    over = {} if full else {"set.simulation.duration": horizon, "chunk_size": max(designs // 2, 1)} | _grid(designs)
    spec = load_sweep(SWEEP, over)
    first = _timed_sweep(spec)
    return first, (first if full else _timed_sweep(spec))


BIKE_SCENARIO = """params = "hung2020"
description = "pure-hydrogen bicycle on the chain's staircase, PI speed control (bench_chain baseline)"
[plant.stack]
cells = 40.0
fuel_pressure = 1.5
[controller]
speed_control = true
speed_reference = 10.19
[signals.grade]
kind = "steps"
times = {times}
values = {values}
[simulation]
duration = {horizon}
solver = "rk4"
step = 0.001
"""
BIKE_SWEEP = """scenario = "{scenario}"
method = "grid"
chunk_size = {chunk}
[vary."plant.stack.fuel_pressure"]
start = 1.2
stop = 2.0
num = {designs}
[keep]
metrics = ["final distance [m]", "max speed [m/s]", "final hydrogen used [mol]", "final stack energy [J]"]
"""


def bike_sweep(designs: int, horizon: float):
    """The baseline: the pure-hydrogen bicycle (hung2020, PI speed loop, RK4 at 1 ms) swept over ``designs``
    hydrogen pressures on the chain's staircase for ``horizon`` s, chunks of half the designs, as the chain's
    sweep; ``(first, second)`` as :func:`sweep`."""
    from h2loop.sweep.spec import load_sweep

    times = [40.0 * i for i in range(int(horizon // 40) + 1)]
    values = [(0.0, 0.017, 0.026)[i % 3] for i in range(len(times))]
    with tempfile.TemporaryDirectory() as d:
        scenario = Path(d) / "bike_staircase.toml"
        scenario.write_text(BIKE_SCENARIO.format(times=times, values=values, horizon=float(horizon)))
        path = Path(d) / "bike.toml"
        path.write_text(BIKE_SWEEP.format(scenario=scenario.as_posix(), chunk=max(designs // 2, 1), designs=designs))
        spec = load_sweep(path)
    first = _timed_sweep(spec)
    return first, _timed_sweep(spec)


def _rate(run, horizon):
    """Design-hours simulated per minute of wall and of CPU time."""
    report, wall, cpu = run
    hours = report.total * horizon / 3600.0
    return 60.0 * hours / wall, 60.0 * hours / cpu


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)

    def opt(name, default):
        return float(argv[argv.index(name) + 1]) if name in argv else default

    horizon, n, sh = opt("--horizon", 600.0), int(opt("--designs", 40)), opt("--sweep-horizon", 120.0)
    (c_first, c_wall, c_cpu), (b_first, b_wall, b_cpu) = rides(horizon)
    label = f"chain: {horizon:g} s staircase + PI"
    recs = [record(label, "h2loop cosim (spec §7)", c_wall, c_first - c_wall, cpu_s=c_cpu),
            record(label, "pure-H2 bicycle (baseline)", b_wall, b_first - b_wall, cpu_s=b_cpu)]
    print(f"chain / bicycle: wall {c_wall / b_wall:.2f}x, CPU {c_cpu / b_cpu:.2f}x "
          f"(chain {c_cpu:.3f} s CPU, bicycle {b_cpu:.3f} s CPU for {horizon:g} s)")
    if "--no-sweep" not in argv:
        recs += _sweeps(n, sh, "--full" in argv)
    print_table(recs)
    return recs


def _sweeps(n, sh, full):
    """Records of the chain's buffer sweep and of the bicycle's baseline sweep; prints the rates."""
    dur = 3600.0 if full else sh
    (c1, c2), recs = sweep(n, sh, full), []
    rc = _rate(c2, dur)
    recs.append(record(f"chain buffer sweep: {c2[0].total} x {dur:g} s", "h2loop sweep (local)", c2[1],
                       None if full else c1[1] - c2[1], c2[0].total, cpu_s=c2[2]))
    line = (f"chain sweep: {c2[0].total} designs of {dur:g} s in {c2[1]:.1f} s wall ({c2[2]:.1f} s CPU): "
            f"{rc[0]:.2f} design-hours per minute of wall, {rc[1]:.2f} per CPU-minute")
    if not full:
        b1, b2 = bike_sweep(n, sh)
        rb = _rate(b2, sh)
        recs.append(record(f"bicycle sweep: {b2[0].total} x {sh:g} s", "h2loop sweep (local, baseline)",
                           b2[1], b1[1] - b2[1], b2[0].total, cpu_s=b2[2]))
        line += (f"; pure-H2 bicycle {rb[0]:.2f} / {rb[1]:.2f}; chain / bicycle cost: wall {rb[0] / rc[0]:.2f}x, "
                 f"CPU {rb[1] / rc[1]:.2f}x")
    print(line)
    print(f"500 designs of 1 h at this rate: {500 / rc[0]:.1f} min wall, {500 / rc[1]:.1f} CPU-minutes (so "
          f"{500 / rc[1] / 2:.1f} min on two free cores; compilation apart)")
    return recs


if __name__ == "__main__":
    main()

"""The ethanol-to-wheel chain (parameter set ethanol_bicycle): a ride against the pure-hydrogen bicycle's, and the
buffer sweep.

Workloads (issue 12):

- a chain ride on the staircase with PI speed control (tick scheme of chain spec §7, solver ``cosim``), compile
  time (first call minus the best later one) apart from run time; the baseline in the same process is the
  pure-hydrogen bicycle (hung2020, RK4 at 1 ms, the same speed loop and route) over the same simulated time;
  target: the chain costs at most 3× the bicycle;
- the buffer sweep, ``sweeps/ethanol_bicycle_buffer.toml`` (volume × pressure set-point) as a user runs it
  (``run_sweep``, the local backend, chunks on two threads), on a reduced grid and horizon; the designs per
  second give the time of the 500-design, 1 h sweep (``--full`` runs that sweep itself).

CPU time (``process_time``) is printed beside the wall time: the machine may be shared.
Run: ``python -m benchmarks.bench_chain [--horizon 600] [--designs 16] [--sweep-horizon 240] [--full]``.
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


def sweep(designs: int, horizon: float, full: bool):
    """``(report, designs)`` of the buffer sweep (reduced unless ``full``) run as ``h2loop sweep`` does."""
    from h2loop.sweep.driver import run_sweep
    from h2loop.sweep.spec import load_sweep

    over = {} if full else {"set.simulation.duration": horizon, "chunk_size": max(designs // 2, 1),
                            "vary.plant.buffer.volume.start": 0.004, "vary.plant.buffer.volume.stop": 0.02,
                            "vary.plant.buffer.volume.num": max(designs // 4, 1),
                            "vary.controller.buffer.pressure_setpoint.start": 1.8,
                            "vary.controller.buffer.pressure_setpoint.stop": 2.4,
                            "vary.controller.buffer.pressure_setpoint.num": 4}
    spec = load_sweep(SWEEP, over)
    with tempfile.TemporaryDirectory() as d:
        report = run_sweep(spec, Path(d) / "sweep", progress=False)
    return report


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)

    def opt(name, default):
        return float(argv[argv.index(name) + 1]) if name in argv else default

    horizon, n, sh = opt("--horizon", 600.0), int(opt("--designs", 16)), opt("--sweep-horizon", 240.0)
    (c_first, c_wall, c_cpu), (b_first, b_wall, b_cpu) = rides(horizon)
    label = f"chain: {horizon:g} s staircase + PI"
    recs = [record(label, "h2loop cosim (spec §7)", c_wall, c_first - c_wall, cpu_s=c_cpu),
            record(label, "pure-H2 bicycle (baseline)", b_wall, b_first - b_wall, cpu_s=b_cpu)]
    print(f"chain / bicycle: wall {c_wall / b_wall:.2f}x, CPU {c_cpu / b_cpu:.2f}x "
          f"(chain {c_cpu:.3f} s CPU, bicycle {b_cpu:.3f} s CPU for {horizon:g} s)")
    if "--no-sweep" not in argv:
        full = "--full" in argv
        c0 = time.process_time()
        rep = sweep(n, sh, full)
        cpu = time.process_time() - c0
        dur = 3600.0 if full else sh
        recs.append(record(f"chain buffer sweep: {rep.total} x {dur:g} s", "h2loop sweep (local, compile incl.)",
                           rep.wall_s, None, rep.total, cpu_s=cpu))
        per_hour = rep.wall_s / rep.total * 3600.0 / dur
        print(f"sweep: {rep.total} designs of {dur:g} s in {rep.wall_s:.1f} s wall ({cpu:.1f} s CPU); "
              f"500 designs of 1 h at this rate: {500 * per_hour / 60:.1f} min (compilation counted in the rate)")
    print_table(recs)
    return recs


if __name__ == "__main__":
    main()

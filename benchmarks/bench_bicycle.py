"""The fuel-cell bicycle (parameter set hung2020): one 120 s slope + PI scenario and the 1000-design sweep.

Workloads (reference specification, section 2):

- the 120 s slope staircase with PI speed control, RK4 at 1 ms, 12,001 logged samples, including the derived
  output columns (stack current and power, propulsion force, flows; ``System.postprocess``): compile time
  (first call minus a later one) apart from run time (best later call); targets 45 ms run, 1 s compile;
- the 1000-design sweep, a 40 × 25 grid k = 10 + 30 a/39, P_fuel = 1 + 2.5 b/24, flat road, no PI, 120 s
  each, one vmapped batch logging every second (x, E_fc and n_H2 exact at 120 s; the window mean of P_fc
  over [110, 120) s from ``ΔE_fc / 10 s``); target 16 s;
- the same grid as a user runs it, ``h2loop sweep sweeps/hung2020_cells_pressure.toml`` (in process:
  ``run_sweep``, chunks of 125 on two threads, every 10 ms tick logged for the maxima, five metrics per
  design written to Parquet), wall time including compilation (``--no-sweep-file`` skips it);
- baseline in the same process: scipy ``solve_ivp`` (RK45, rtol 1e-8, atol 1e-10) restarted on every 10 ms
  interval with d and G held, on the same equations written here in plain numpy (with the same controller
  in Python), for the single scenario; for the sweep, the C reference of the spec (``benchmarks/ebike_flat.c``,
  ``-O3 -march=native``, one design after another on one thread; target: h2loop's batch <= 0.35x its time).

Run: ``python -m benchmarks.bench_bicycle`` (``--no-sweep``, ``--no-scipy`` or ``--no-c`` to skip a part, ``--threads``
to also run the sweep as two halves on two threads).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

import h2loop
from h2loop import params
from h2loop.core import Scenario, SolverOptions
from h2loop.systems import bicycle as bike

from .common import print_table, record, timed

T_END, TS = 120.0, 0.01


def _scenario(log_interval=None):
    return Scenario(T_END, {"grade": bike.slope_staircase()}, solver=SolverOptions("rk4", 1e-3),
                    log_interval=log_interval)


def numpy_model(ps):
    """Right-hand side and stack voltage of the spec (section 2) in plain numpy/math, for scipy."""
    v = ps.values()
    R, F, g = v["plant.constants.gas_constant"], v["plant.constants.faraday"], v["plant.constants.gravity"]
    T, k, A = v["plant.stack.temperature"], v["plant.stack.cells"], v["plant.stack.cell_area"]
    e_n = 1.229 - 8.5e-4 * (T - 298.15) + R * T / (2 * F) * math.log(
        v["plant.stack.fuel_pressure"] * math.sqrt(0.21 * v["plant.stack.air_pressure"]))
    b = R * T / (0.5 * 2 * F)
    Kb, Ra, La = v["plant.motor.back_emf_constant"], v["plant.motor.resistance"], v["plant.motor.inductance"]
    J, B1, eta = v["plant.motor.inertia"], v["plant.motor.viscous_friction"], v["plant.converter.efficiency"]
    Rw, Lc, gam = v["plant.bike.wheel_radius"], v["plant.bike.crank_length"], v["plant.bike.gear_ratio"]
    M = v["plant.bike.mass"] + v["plant.rider.mass"]
    Fh, CdA, Cr, rho = v["plant.rider.pedal_force"], v["plant.bike.drag_area"], \
        v["plant.bike.rolling_coefficient"], v["plant.air.density"]

    def vs(i_st):
        j = min(i_st / A, 0.999 * 1.4)
        return k * (e_n - b * math.log((j + 2e-3) / 1e-6) - 0.15 * j - 0.05 * math.log(1.4 / (1.4 - j)))

    def f(t, y, d, G):
        _, vel, ia, th, _, _ = y
        w = vel / Rw
        ip = max(ia, 0.0)
        i_st = d * ip / eta
        V = vs(i_st)
        ua = d * V
        dia = 0.0 if (ia <= 0 and ua <= Kb * w) else (ua - Ra * ia - Kb * w) / La
        tr = Lc * Fh * abs(math.cos(th)) / gam
        fw = 0.5 * rho * CdA * vel * abs(vel)
        fr = M * g * Cr / math.sqrt(1 + G * G)
        dv = ((tr + Kb * ip - B1 * w) / Rw - M * g * G - fw - fr) / (M + J / Rw**2)
        return [vel, dv, dia, w / gam, V * i_st, k * i_st / (2 * F)]

    return f, vs


def scipy_run(ps):
    """The slope + PI scenario with solve_ivp restarted every 10 ms; returns the final state."""
    from scipy.integrate import solve_ivp

    f, vs = numpy_model(ps)
    c = ps.values()
    Kb, Ra, Rw = c["plant.motor.back_emf_constant"], c["plant.motor.resistance"], c["plant.bike.wheel_radius"]
    eta, LcFh = c["plant.converter.efficiency"], c["plant.bike.crank_length"] * c["plant.rider.pedal_force"]
    y = np.zeros(6)
    tau, integ, d = 0.0, 0.0, 0.0
    for n in range(int(round(T_END / TS)) + 1):
        G = 0.0 if n < 4000 else 0.017 if n < 8000 else 0.026
        vel = y[1]
        tau += (TS / 0.5) * (LcFh * abs(math.cos(y[3])) - tau)
        s = min(max(tau / 10.0, 0.0), 1.0)
        e = 10.19 - vel
        u = 1.0 + 0.8 * e + integ
        V = vs(d * max(y[2], 0.0) / eta)
        d_lim = (Kb * vel / Rw + Ra * 22.0) / V
        d = max(0.0, min(s * min(max(u, 0.0), 1.6), d_lim))
        if not ((d < u and e > 0) or (u < 0 and e < 0)):
            integ += 0.4 * TS * e
        if n == 12000:
            break
        sol = solve_ivp(f, (n * TS, (n + 1) * TS), y, method="RK45", rtol=1e-8, atol=1e-10, args=(d, G))
        y = sol.y[:, -1].copy()
        y[2] = max(y[2], 0.0)
    return y


def sweep_params(system):
    """The spec's 40 × 25 grid as one batched parameter pytree (through the system's parameter binding)."""
    designs = [system.values_for({"plant.stack.cells": 10 + 30 * a / 39,
                                  "plant.stack.fuel_pressure": 1 + 2.5 * b / 24})[0]
               for a in range(40) for b in range(25)]
    return h2loop.sim.stack(designs)


def c_reference_row(trs, h2loop_s):
    """The same 1000-design grid through the C reference (``benchmarks/ebike_flat.c``, one thread), its agreement
    with h2loop's batch on x, E_fc and n_H2 at 120 s, and h2loop's time as a fraction of the C time."""
    import tempfile

    from . import c_reference

    if c_reference.compiler() is None:
        print("C reference skipped: no C compiler")
        return None
    designs = [(10 + 30 * a / 39, 1 + 2.5 * b / 24) for a in range(40) for b in range(25)]
    with tempfile.TemporaryDirectory() as tmp:
        out, seconds = c_reference.ride(c_reference.build(tmp), designs, T_END)
    got = np.stack([trs["distance [m]"][:, -1], trs["stack energy [J]"][:, -1], trs["hydrogen used [mol]"][:, -1]], 1)
    rel = float(np.max(np.abs(got - out[:, [0, 2, 3]]) / np.maximum(np.abs(out[:, [0, 2, 3]]), 1e-6)))
    return record("bicycle: 1000-design sweep (40 x 25), 120 s", "C reference, 1 thread (baseline)", seconds,
                  designs=1000, max_rel_vs_h2loop=rel, h2loop_over_c=h2loop_s / seconds)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ps = params.load("hung2020").with_overrides({"controller.speed_control": True})
    system = bike.build(ps)
    sc = _scenario()
    def single():  # the run plus the derived columns (I_st, P_fc, F_p, flows) on all 12,001 samples
        return system.postprocess(h2loop.simulate(system.plant, system.controllers, sc))

    first, best, tr = timed(single, repeat=5)
    recs = [record("bicycle: 120 s slope + PI, RK4 1 ms", "h2loop simulate + outputs", best, first - best)]
    if "--no-scipy" not in argv:
        t0 = time.perf_counter()
        y = scipy_run(ps)
        wall = time.perf_counter() - t0
        rel = abs(y[0] - tr["distance [m]"][-1]) / tr["distance [m]"][-1]
        recs.append(record("bicycle: 120 s slope + PI, RK4 1 ms", "scipy solve_ivp RK45 (baseline)", wall,
                           rel_distance_vs_rk4=rel))
    if "--no-sweep" not in argv:
        flat = bike.build(params.load("hung2020"))
        scs = Scenario(T_END, {"grade": flat.signals["grade"]}, solver=SolverOptions("rk4", 1e-3),
                       log_interval=1.0)
        bp = sweep_params(flat)
        first_s, best_s, trs = timed(lambda: h2loop.batch(flat.plant, flat.controllers, scs, plant_params=bp),
                                     repeat=1)
        e = trs["stack energy [J]"]
        p_mean = (e[:, -1] - e[:, -11]) / 10.0
        recs.append(record("bicycle: 1000-design sweep (40 x 25), 120 s", "h2loop batch (vmap)", best_s,
                           first_s - best_s, designs=1000, p_fc_max_design_W=float(p_mean.max()),
                           failed=int(np.sum(trs.status != 0))))
        c_row = c_reference_row(trs, best_s) if "--no-c" not in argv else None
        recs += [c_row] if c_row else []
        if "--threads" in argv:  # two halves of 500 designs on two threads (XLA releases the GIL)
            from concurrent.futures import ThreadPoolExecutor

            import jax

            halves = [jax.tree_util.tree_map(lambda a, sl=sl: a[sl], bp)
                      for sl in (slice(0, 500), slice(500, None))]

            def two():
                with ThreadPoolExecutor(2) as ex:
                    return list(ex.map(
                        lambda q: h2loop.batch(flat.plant, flat.controllers, scs, plant_params=q), halves))

            first_t, best_t, parts = timed(two, repeat=1)
            e2 = np.concatenate([q["stack energy [J]"] for q in parts])
            np.testing.assert_allclose(e2, e, rtol=1e-12)
            recs.append(record("bicycle: 1000-design sweep (40 x 25), 120 s", "h2loop batch, 2 threads x 500",
                               best_t, first_t - best_t, designs=1000))
    if "--no-sweep" not in argv and "--no-sweep-file" not in argv:
        import tempfile
        from pathlib import Path

        from h2loop.sweep import load_sweep, run_sweep

        spec = load_sweep(Path(__file__).resolve().parents[1] / "sweeps" / "hung2020_cells_pressure.toml")
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            rep = run_sweep(spec, Path(tmp) / "out", progress=False)
            wall = time.perf_counter() - t0
        recs.append(record("bicycle: 1000-design sweep (40 x 25), 120 s", "h2loop sweep (file, incl. compile)",
                           wall, designs=rep.computed, failed=rep.failed))
    print_table(recs)
    r0 = recs[0]
    print(f"single scenario: {1e3 * r0['wall_s']:.1f} ms after compile (target 45 ms), compile "
          f"{r0['compile_s']:.2f} s (target 1 s)")
    for r in recs[1:]:
        if r["implementation"].startswith("C reference"):
            print(f"C reference: {r['wall_s']:.2f} s on one thread; h2loop batch = {r['h2loop_over_c']:.2f}x it "
                  f"(target 0.35x); x, E_fc, n_H2 agree to {r['max_rel_vs_h2loop']:.1e} relative")
        elif r["implementation"].startswith("scipy"):
            print(f"scipy baseline: {r['wall_s']:.2f} s = {r['wall_s'] / r0['wall_s']:.0f}x the h2loop run; "
                  f"final distance differs by {r['rel_distance_vs_rk4']:.1e} relative")
        elif r["compile_s"] is None:
            print(f"sweep as a user runs it ({r['implementation']}): {r['wall_s']:.2f} s")
        else:
            print(f"sweep ({r['implementation']}): {r['wall_s']:.2f} s after compile (target 16 s), compile "
                  f"{r['compile_s']:.2f} s")
    return recs


if __name__ == "__main__":
    main()

"""The hybrid study's cases: its sweeps (written as sweep files, run by :func:`h2loop.sweep.run_sweep`) and the
stack-only baseline (hybrid.md §8).

Every energy manager and route is one sweep of stack cells × battery capacity: the strategy and the route
change what is built (structural keys), the cells and the capacity are numbers of the built system (one
compilation per sweep). The sweep and scenario files are written into ``sweeps/`` of the study's folder, so
that any of them can be re-run with ``h2loop sweep``. The baseline is the stack-only e-bike (parameter set
``hung2020`` at the hybrid set's stack values, PI speed control at 10.19 m/s) on the same route by distance, a
computation of the study (one batch over the stack sizes).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ... import params as registry
from ...controllers.route import RouteSchedule
from ...core.scenario import Scenario, SolverOptions
from ...io.route_file import reference_route
from ...sim import batch, stack
from ...systems.bicycle import build as build_bicycle
from ...systems.bicycle import with_outputs
from ...systems.hybrid_metrics import H2_MOLAR_MASS
from ..sweep_case import Computation, SweepCase

__all__ = ["EMS", "QUICK_EMS", "ROUTES", "GRIDS", "cases", "sweep_cases", "baseline"]

EMS = ("thermostat", "follower", "fuzzy", "ecms")
ROUTES = {  # name: (reference route, laps, t_max [s])  (hybrid.md §6.4)
    "R1": ("hung2020_staircase", 1, 150.0),
    "R2": ("hung2020_hills", 4, 1000.0),
}
GRIDS = {  # (quick, route): (cells, capacities [A h], chunk size)
    (False, "R1"): (list(np.arange(20.0, 41.0)), list(np.arange(4.0, 17.0)), 91),
    (False, "R2"): ([20.0, 25.0, 30.0, 35.0, 40.0], [4.0, 8.0, 16.0], 15),
    (True, "R1"): ([20.0, 40.0], [8.0], 2),
}
"""Full study: R1 on 21 stack sizes (every cell count 20-40) × 13 capacities (4-16 Ah), 273 designs per energy
manager, 1092 in all; R2 (4 laps) on the spec's 5 × 3 grid, 60 designs. Quick: R1, k = 20 and 40 at 8 Ah."""
QUICK_EMS = ("follower",)
"""The quick run's energy managers: one sweep (each energy manager is a program of its own to trace)."""
SPEED = 10.19
KEEP = ["hydrogen [g/km]", "SOC-corrected hydrogen [g/km]", "SOC change [-]", "charge sustained",
        "energy balance residual [-]", "max stack ramp [W/s]", "RMS stack ramp [W/s]", "p95 stack ramp [W/s]",
        "share of EMS ticks at the ramp limit [-]", "thermostat switchings [-]", "time above rating [s]",
        "min speed after 200 m [m/s]", "ride feasible", "finished", "finish time [s]", "battery limit",
        "peak charge C-rate [1/h]", "peak discharge C-rate [1/h]", "min bus voltage [V]",
        "cell_voltage_window_left", "battery throughput [A h]", "stack mean efficiency [-]"]


def _scenario_text(route: str) -> str:
    name, laps, t_max = ROUTES[route]
    return (f'# Written by h2loop study hybrid_bicycle: route {route} ({name}, {laps} lap(s)), hybrid.md §8.\n'
            f'params = "hung2020_hybrid"\ndescription = "hybrid bicycle on route {route}"\n\n'
            f'[controller]\nroute = "{name}"\nroute_laps = {float(laps)}\nspeed_reference = {SPEED}\n\n'
            f'[simulation]\nduration = {t_max}\nsolver = "rk4"\nstep = 0.001\n')


def _sweep_text(route: str, ems: str, quick: bool) -> str:
    cells, caps, chunk = GRIDS[(quick, route)]
    keep = ", ".join(f'"{k}"' for k in KEEP)
    return (f"# Written by h2loop study hybrid_bicycle: stack cells x battery capacity, energy manager {ems}, "
            f"route {route}.\n"
            f'scenario = "scenario_{route}.toml"\ndescription = "cells x capacity, {ems}, {route}"\n'
            f'method = "grid"\nchunk_size = {chunk}\n\n[set]\n"controller.ems.kind" = "{ems}"\n\n'
            f'[vary."plant.stack.cells"]\nvalues = {[float(c) for c in cells]}\n\n'
            f'[vary."plant.battery.capacity"]\nvalues = {[float(q) for q in caps]}\n\n'
            f"[keep]\nmetrics = [{keep}]\n")


def sweep_cases(quick: bool) -> tuple[SweepCase, ...]:
    """One sweep per route and energy manager: its scenario and sweep files in ``sweeps/`` of the study's
    folder, its results in ``sweeps/<ems>_<route>/``."""
    out = []
    for route in ROUTES:
        if (quick, route) not in GRIDS:
            continue
        for ems in QUICK_EMS if quick else EMS:
            files = {f"sweeps/scenario_{route}.toml": _scenario_text(route),
                     f"sweeps/{ems}_{route}.toml": _sweep_text(route, ems, quick)}
            out.append(SweepCase(f"{ems} {route}", files, f"sweeps/{ems}_{route}.toml", f"sweeps/{ems}_{route}",
                                 f"sweep {route}, {ems}"))
    return tuple(out)


def cases(quick: bool) -> tuple:
    """The sweeps, then the stack-only baseline of each route (one batch over the stack sizes of its grid)."""
    bases = tuple(Computation(f"baseline {route}", lambda runs, ps, route=route: baseline(GRIDS[(quick, route)][0],
                                                                                           route),
                              "stack-only baseline" if i == 0 else "")
                  for i, route in enumerate(r for r in ROUTES if (quick, r) in GRIDS))
    return sweep_cases(quick) + bases


def baseline(cells, route: str = "R1") -> dict:
    """The stack-only e-bike on ``route`` for each stack size in ``cells``, in one batch.

    Returns per cell count: ``hydrogen [g/km]`` up to the finish tick (first ``x_n ≥ L``), ``min speed after
    200 m [m/s]``, ``ride feasible`` (``≥ 0.97 v_ref``, finished) and ``finish time [s]``.
    """
    hyb = registry.load("hung2020_hybrid")
    name, laps, t_max = ROUTES[route]
    ps = registry.load("hung2020").with_overrides({
        "controller.speed_control": True, "controller.speed_reference": SPEED,
        "plant.stack.fuel_pressure": hyb["plant.stack.fuel_pressure"]})
    system = build_bicycle(ps)
    ts = float(ps["controller.sample_time"])
    r = reference_route(name, laps)
    controllers = (RouteSchedule(r.distance, r.grade, sample_time=ts), *system.controllers)
    system = dataclasses.replace(system, controllers=controllers, signals={})
    pp = stack([system.values_for({"plant.stack.cells": float(k)})[0] for k in cells])
    scen = Scenario(t_max, {}, solver=SolverOptions("rk4", step=0.001))
    traj = with_outputs(batch(system.plant, system.controllers, scen, plant_params=pp), system.plant, pp)
    x, v = np.asarray(traj["distance [m]"]), np.asarray(traj["speed [m/s]"])
    n_h2, t = np.asarray(traj["hydrogen used [mol]"]), np.asarray(traj["time [s]"])
    out = {}
    for i, k in enumerate(cells):
        done = np.nonzero(x[i] >= r.length)[0]
        f = done[0] if done.size else x.shape[1] - 1
        far = x[i, : f + 1] >= 200.0
        v_min = float(v[i, : f + 1][far].min()) if np.any(far) else float("nan")
        out[float(k)] = {"hydrogen [g/km]": 1000.0 * H2_MOLAR_MASS * float(n_h2[i, f]) / float(x[i, f]),
                         "min speed after 200 m [m/s]": v_min, "finish time [s]": float(t[i, f]),
                         "finished": bool(done.size), "ride feasible": bool(done.size and v_min >= 0.97 * SPEED)}
    return out

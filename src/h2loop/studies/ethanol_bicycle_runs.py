"""The rides of the ethanol-chain study: the chain on the staircase and on the flat, the pure-hydrogen bicycle on
the same route, and the tuning of the reformer loops by optimisation.

Every ride is timed warm (the second call of a compiled run), so that the chain's cost can be compared with the
pure-hydrogen bicycle's over the same simulated time.
"""

from __future__ import annotations

import time

import numpy as np

from .. import params as registry
from .. import sim
from ..analysis import ise_plus_effort, optimize_pi
from ..core.errors import H2loopError
from ..core.scenario import Scenario, SolverOptions
from ..core.signal import Constant
from ..systems import bicycle as bike
from ..systems import ethanol_bicycle as chain
from ..systems.ethanol_bicycle_reformer import reformer_residual

__all__ = ["chain_ride", "bicycle_ride", "tuning_gains", "optimise_tuning", "TUNING_KEYS", "PENALTY"]

TUNING_KEYS = ("controller.reformer.kp1", "controller.reformer.ki1", "controller.reformer.kp2",
               "controller.reformer.ki2")
PENALTY = 1e6
"""Cost of gains whose ride fails (keeps Nelder-Mead's comparisons defined)."""


def _timed(fn):
    """``(result of the second call, its wall time [s], its CPU time [s])``: the first call compiles."""
    fn()
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def chain_ride(ps, duration: float, flat: bool = False) -> dict:
    """The chain over ``duration`` (staircase, or ``flat``): trajectory, summary, balances, timing."""
    system = chain.build(ps)
    signals = dict(system.signals) | ({"grade": Constant(0.0)} if flat else {})
    sc = Scenario(duration, signals=signals, solver=SolverOptions("cosim"), log_interval=1.0)
    traj, wall, cpu = _timed(lambda: sim.simulate(system.plant, system.controllers, sc))
    traj = system.postprocess(traj)
    from ..systems.ethanol_bicycle_report import balances

    res = reformer_residual(traj.columns, system.plant.chain)
    return {"traj": traj, "summary": system.summarize(traj), "balances": balances(traj.columns, ps),
            "residual": res, "wall": wall, "cpu": cpu}


def bicycle_ride(ps, duration: float) -> dict:
    """The pure-hydrogen bicycle (hung2020 stack at its fuel pressure) on the chain's route and speed loop."""
    values = {k: ps[k] for k in ("controller.speed_control", "controller.speed_reference")}
    hps = registry.load("hung2020").with_overrides(values)
    system = bike.build(hps)
    sc = Scenario(duration, signals={"grade": chain.staircase()}, solver=SolverOptions("rk4", 1e-3),
                  log_interval=1.0)
    traj, wall, cpu = _timed(lambda: sim.simulate(system.plant, system.controllers, sc))
    traj = system.postprocess(traj)
    c = traj.columns
    return {"traj": traj, "distance": float(c["distance [m]"][-1]), "energy": float(c["stack energy [J]"][-1]),
            "hydrogen": float(c["hydrogen used [mol]"][-1]), "wall": wall, "cpu": cpu,
            "fuel pressure": float(hps["plant.stack.fuel_pressure"])}


def tuning_gains(ps, table3) -> dict:
    """The reformer tunings: ``Table 3`` (García et al. 2012, structure 1) and ``SIMC`` (the set's gains)."""
    return {"Table 3": [float(v) for v in table3], "SIMC": [float(ps[k]) for k in TUNING_KEYS]}


def optimise_tuning(ps, start, duration: float, evaluations: int) -> dict:
    """SIMC refined by Nelder-Mead (log-scale factors of the four gains, ``evaluations`` rides of ``duration``).

    Cost: ``∫((p_B − p_set)/p_set)² dt + ∫((F_CO/F_H2 − r_CO)/r_CO)² dt`` over the staircase ride: the buffer
    pressure the outer loop must hold and the CO/H2 ratio the PrOx design point needs.
    """
    system = chain.build(ps)
    sc = Scenario(duration, signals=dict(system.signals), solver=SolverOptions("cosim"), log_interval=1.0)
    sup = system.controllers[0]
    g0 = np.asarray(start, dtype=float)
    p_set, r_co = float(ps["controller.buffer.pressure_setpoint"]), float(ps["controller.reformer.co_ratio"])
    costs = []

    def cost(x):
        g = g0 * np.exp(x)
        inner = {**sup.params["inner"], "kp": np.array([g[0], g[2]]), "ki": np.array([g[1], g[3]])}
        try:
            tr = sim.simulate(system.plant, system.controllers, sc,
                              controller_params=({**sup.params, "inner": inner},))
        except H2loopError:
            costs.append(PENALTY)
            return PENALTY
        c = tr.columns
        t = np.asarray(c["time [s]"])
        e_p = (np.asarray(c["buffer pressure [bar]"]) - p_set) / p_set
        e_r = (np.asarray(c["reformer CO [mol/s]"]) / np.asarray(c["reformer H2 [mol/s]"]) - r_co) / r_co
        j = ise_plus_effort(t, e_p, np.zeros_like(e_p)) + ise_plus_effort(t, e_r, np.zeros_like(e_r))
        costs.append(float(j) if np.isfinite(j) else PENALTY)
        return costs[-1]

    t0 = time.perf_counter()
    simplex = np.vstack([np.zeros(4), 0.5 * np.eye(4)])
    r = optimize_pi(cost, np.zeros(4), bounds=[(-np.log(10.0), np.log(10.0))] * 4, method="Nelder-Mead",
                    options={"maxfev": max(evaluations - 1, 5), "initial_simplex": simplex, "xatol": 1e-3,
                             "fatol": 1e-8})
    return {"gains": (g0 * np.exp(r["x"])).tolist(), "cost SIMC": costs[0], "cost": float(r["fun"]),
            "evaluations": len(costs), "wall [s]": time.perf_counter() - t0}

"""The rides of the ethanol-chain study as typed results (the chain on the staircase and on the flat, the
pure-hydrogen bicycle on the same route), the reformer tunings and their refinement by optimisation.

Every ride is timed warm (its case runs twice, the second run is kept), so that the chain's cost can be compared
with the pure-hydrogen bicycle's over the same simulated time.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping

import numpy as np

from ... import sim
from ...analysis import ise_plus_effort, optimize_pi
from ...core.errors import H2loopError
from ...core.scenario import Scenario, SolverOptions
from ...systems import ethanol_bicycle as chain
from ...systems.ethanol_bicycle_reformer import reformer_residual

__all__ = ["Ride", "BicycleRide", "chain_ride", "bicycle_ride", "tuning_gains", "optimise_tuning", "TUNING_KEYS",
           "TABLE3", "PENALTY"]

TUNING_KEYS = ("controller.reformer.kp1", "controller.reformer.ki1", "controller.reformer.kp2",
               "controller.reformer.ki2")
TABLE3 = (4e-2, 7.3e-3, -0.9, -0.6)
"""García et al. (2012) Table 3, structure 1 (K_p1, K_i1, K_p2, K_i2)."""
PENALTY = 1e6
"""Cost of gains whose ride fails (keeps Nelder-Mead's comparisons defined)."""


@dataclasses.dataclass(frozen=True)
class Ride:
    """A chain ride: its trajectory (every output), the system's summary, the balances (downstream atoms, the
    H2 ledger), the residual across the reformer per element and its warm wall and CPU time."""

    trajectory: object
    summary: Mapping[str, float]
    balances: Mapping[str, np.ndarray]
    residual: np.ndarray
    wall_s: float
    cpu_s: float


@dataclasses.dataclass(frozen=True)
class BicycleRide:
    """The pure-hydrogen bicycle on the chain's route: distance [m], stack energy [J], hydrogen [mol], the
    stack's fuel pressure [bar] and the ride's warm wall and CPU time."""

    trajectory: object
    distance: float
    energy: float
    hydrogen: float
    fuel_pressure: float
    wall_s: float
    cpu_s: float


def chain_ride(run, ps) -> Ride:
    """The :class:`Ride` of a case run of the chain (``ps``: the chain's parameter set)."""
    from ...systems.ethanol_bicycle_report import balances

    system = run.system
    traj = system.postprocess(run.trajectory)
    res = reformer_residual(traj.columns, system.plant.chain)
    return Ride(traj, system.summarize(traj), balances(traj.columns, ps), res, run.wall_s, run.cpu_s)


def bicycle_ride(run) -> BicycleRide:
    """The :class:`BicycleRide` of the case run of the pure-hydrogen bicycle (parameter set hung2020)."""
    traj = run.system.postprocess(run.trajectory)
    c = traj.columns
    return BicycleRide(traj, float(c["distance [m]"][-1]), float(c["stack energy [J]"][-1]),
                       float(c["hydrogen used [mol]"][-1]), float(run.params["plant.stack.fuel_pressure"]),
                       run.wall_s, run.cpu_s)


def tuning_gains(ps) -> dict:
    """The reformer tunings: ``Table 3`` (García et al. 2012, structure 1) and ``SIMC`` (the set's gains)."""
    return {"Table 3": [float(v) for v in TABLE3], "SIMC": [float(ps[k]) for k in TUNING_KEYS]}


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

"""h2loop's optimisation tuner for García et al. (2012): SIMC gains refined by Nelder-Mead on ISE + λ·effort.

For each structure the four PI gains start from SIMC and are scaled by ``exp(x)`` (``x`` per gain, bounded
to ×0.1…×10 so signs never flip) to minimise (:func:`h2loop.analysis.ise_plus_effort`, summed over loops)

    J = Σ_i ∫ e_i² dt + λ Σ_j ∫ m_j² dt,   e_i = (y_i / r_i − 1) / δ,   m_j = Δu_j / (u0_j δ),

``e_i`` the relative error of F_H2 and F_CO from their references and ``m_j`` the move of manipulated input
``j`` over one 1 s controller tick, both normalised by the size δ = 0.2 % of the set-point changes (so J is in
seconds), λ = :data:`WEIGHT`. Penalising the tick-to-tick moves (not the distance from nominal, which the
set-point change itself fixes) weighs aggressive proportional kicks and oscillating inputs.

Scenario: a shortened version of the set-point test, :data:`HORIZON` = 500 s (the quick-mode horizon, so
the quick study reuses its compiled loop), CO reference +δ at 20 s, H2 reference ±δ at 250 s. The changes
are small so that every structure can reach them at steady state inside the actuator limits on this model
(the published 1-10 % changes are not reachable with structures 3-5): H2 rises for structures 1-2, falls for
3 and 5 (F_H2 sits near its maximum in T_F2), and is held for 4, where no small H2 change is reachable
together with the CO change (g(F_H2, T_in) ≈ −0.0017).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ...analysis import ise_plus_effort, optimize_pi
from ...core.errors import H2loopError
from ...systems import reformer as ref
from .cases import loop_case, refs, run
from .model import INPUT_NAMES, OUTPUT_NAMES

__all__ = ["WEIGHT", "HORIZON", "DELTA", "H2_SIGN", "Optimised", "scenario", "cost", "optimise"]

WEIGHT = 0.1
"""λ: weight of the normalised input moves against the normalised ISE."""
HORIZON = 500.0
"""Length of the optimisation scenario [s]."""
DELTA = 0.002
"""Size of the set-point changes of the optimisation scenario (relative)."""
H2_SIGN = {1: 1.0, 2: 1.0, 3: -1.0, 4: 0.0, 5: -1.0}
"""Direction of the H2 change per structure (reachable at steady state, see the module docstring)."""
_PENALTY = 1e12  # cost of gains whose run fails or is not finite (keeps Nelder-Mead's comparisons defined)


@dataclasses.dataclass(frozen=True)
class Optimised:
    """The optimisation tuner's result for one structure."""

    gains: tuple[float, float, float, float]
    simc_gains: tuple[float, float, float, float]
    """The start."""
    cost_simc: float
    """J at the start [s]."""
    cost: float
    """J of the optimised gains [s]."""
    evaluations: int
    """Closed-loop runs used."""
    wall_s: float
    """Wall time of the optimisation [s]."""


def scenario(structure: int) -> dict:
    """The optimisation scenario of ``structure`` in the study's layout (``duration``, ``H2``, ``CO``)."""
    return {"duration": HORIZON, "H2": (250.0, H2_SIGN[structure] * DELTA), "CO": (20.0, DELTA)}


def cost(ctx, structure: int, gains, sc=None) -> float:
    """J of the closed loop of ``structure`` with ``gains`` (kp1, ki1, kp2, ki2) on ``scenario(structure)``."""
    sc = sc or scenario(structure)
    try:
        tr = run(loop_case(ctx, f"optimisation S{structure}", structure, gains, sc["duration"], refs(sc))).trajectory
    except H2loopError:
        return _PENALTY
    t = tr.t
    J = 0.0
    for o, r in zip(OUTPUT_NAMES, ref.REFERENCES, strict=True):
        e = (np.asarray(tr[f"{o} [mol/s]"]) / np.asarray(tr[ref.column(r)]) - 1) / DELTA
        J += ise_plus_effort(t, e, np.zeros_like(e))
    for n in ref.STRUCTURES[structure]:
        u = np.asarray(tr[ref.column(n)])
        m = np.diff(u, prepend=u[0]) / (ctx.u0[INPUT_NAMES.index(n)] * DELTA)
        J += ise_plus_effort(t, np.zeros_like(m), m, WEIGHT)
    return float(J) if np.isfinite(J) else _PENALTY


def optimise(ctx, structure: int, start, max_evals: int) -> Optimised:
    """Nelder-Mead on the log-scale factors of the four gains from ``start`` (SIMC), ``max_evals`` runs.

    The budget counts every run: the start, the initial simplex (5 vertices: the start and each gain ×1.65)
    and the iterations. Returns the optimised gains, J before and after, the runs used and the wall time.
    """
    g0 = np.asarray(start, dtype=float)
    costs = []

    def J(x):
        costs.append(cost(ctx, structure, g0 * np.exp(x)))
        return costs[-1]

    simplex = np.vstack([np.zeros(4), 0.5 * np.eye(4)])
    t0 = time.perf_counter()
    r = optimize_pi(
        J,
        np.zeros(4),
        bounds=[(-np.log(10.0), np.log(10.0))] * 4,
        method="Nelder-Mead",
        options={"maxfev": max_evals - 1, "initial_simplex": simplex, "xatol": 1e-3, "fatol": 1e-6},
    )
    return Optimised(tuple((g0 * np.exp(r["x"])).tolist()), tuple(g0.tolist()),
                     costs[0],  # optimize_pi scores the start first
                     r["fun"], len(costs), time.perf_counter() - t0)

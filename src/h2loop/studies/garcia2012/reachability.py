"""Whether each structure can reach the published set-point targets at steady state on this model.

Newton on the relative moves of a structure's two inputs puts (F_H2, F_CO) at ``y0 (1 + d)``; the moves are
compared with the actuator limits of docs/studies/garcia2012.md §4 (spec §15), beside the small-signal
estimate ``G_s⁻¹ Δy`` of the scaled gain matrix.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...systems import reformer as ref
from .model import INPUT_NAMES, Context

__all__ = ["Reach", "Targets", "reachability", "targets", "status"]


@dataclasses.dataclass(frozen=True)
class Reach:
    """The steady moves of a structure's inputs that meet one target, and whether they are allowed."""

    structure: int
    inputs: tuple[str, str]
    d_h2: float
    """Target change of F_H2 [%]."""
    d_co: float
    """Target change of F_CO [%]."""
    converged: bool
    """Whether a steady state meets both targets in the physical range."""
    moves: tuple[float, float] | None
    """The steady moves [% of nominal] (None when Newton did not converge)."""
    linear_moves: tuple[float, float] | None
    """The small-signal estimate [%] (None without a gain matrix)."""
    within_limits: bool
    limits: tuple[tuple[float, float], tuple[float, float]]
    """(lower limits, upper limits) of the two inputs [% of nominal]."""


@dataclasses.dataclass(frozen=True)
class Targets:
    """One structure's reachability of its published targets, of its CO change alone and of +10 %/+10 %."""

    published: Reach
    co_only: Reach
    ten_ten: Reach


def _newton(ctx, idx, target, phys_lo, phys_hi, iters):
    z = np.zeros(2)  # relative moves of the two inputs
    eps = 1e-4
    for _ in range(iters):
        U = np.tile(ctx.u0, (3, 1))
        U[:, idx] *= 1 + z
        U[1, idx[0]] = ctx.u0[idx[0]] * (1 + z[0] + eps)
        U[2, idx[1]] = ctx.u0[idx[1]] * (1 + z[1] + eps)
        Y = ctx.steady(U) / ctx.y0
        r = Y[0] - target
        if np.max(np.abs(r)) < 1e-9:
            return z, True
        J = np.stack([(Y[1] - Y[0]) / eps, (Y[2] - Y[0]) / eps], axis=1)
        try:
            dz = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            break
        dz *= min(1.0, 0.2 / max(np.max(np.abs(dz)), 1e-300))
        z = np.clip(z + dz, phys_lo, phys_hi)
    return z, False


def reachability(ctx: Context, structure: int, d_h2: float, d_co: float, G=None, iters: int = 40) -> Reach:
    """Steady inputs that put (F_H2, F_CO) at ``y0 (1 + d)`` with the structure's two inputs (Newton).

    Newton on the relative moves of the two inputs, damped to 20 % per iteration, inside the physical range
    (flows −90 %…+200 %, temperatures 400…900 K). Returns the moves [%] when a steady solution exists,
    whether they lie within the actuator limits (spec §15), and the small-signal estimate ``G_s⁻¹ Δy``
    from the scaled gain matrix ``G`` (2 × 6) when given.
    """
    names = ref.STRUCTURES[structure]
    idx = [INPUT_NAMES.index(n) for n in names]
    lim = [ref.limits(ctx.params, n) for n in names]
    lo = np.array([a for a, _ in lim]) / ctx.u0[idx] - 1
    hi = np.array([b for _, b in lim]) / ctx.u0[idx] - 1
    flow = [ref.unit(n) == "mol/s" for n in names]  # a flow, else a temperature [K]
    phys_lo = np.array([-0.9 if f else 400.0 / ctx.u0[i] - 1 for f, i in zip(flow, idx, strict=True)])
    phys_hi = np.array([2.0 if f else 900.0 / ctx.u0[i] - 1 for f, i in zip(flow, idx, strict=True)])
    z, ok = _newton(ctx, idx, np.array([1 + d_h2, 1 + d_co]), phys_lo, phys_hi, iters)
    linear = None
    if G is not None:
        linear = tuple((100 * np.linalg.solve(np.asarray(G)[:, idx], np.array([d_h2, d_co]))).tolist())
    inside = bool(ok and np.all(z >= lo - 1e-12) and np.all(z <= hi + 1e-12))
    return Reach(structure, names, 100 * d_h2, 100 * d_co, ok, tuple((100 * z).tolist()) if ok else None, linear,
                 inside, (tuple((100 * lo).tolist()), tuple((100 * hi).tolist())))


def targets(ctx: Context, G) -> dict[int, Targets]:
    """Every structure's :class:`Targets` (its published scenario of ``ref.SETPOINT_SCENARIOS``)."""
    out = {}
    for s in ref.STRUCTURES:
        sc = ref.SETPOINT_SCENARIOS[s]
        out[s] = Targets(reachability(ctx, s, sc["H2"][1], sc["CO"][1], G),
                         reachability(ctx, s, 0.0, sc["CO"][1], G), reachability(ctx, s, 0.10, 0.10, G))
    return out


def _moves(names, moves):
    return ", ".join(f"{n} {m:+.1f} %" for n, m in zip(names, moves, strict=True))


def status(r: Reach) -> str:
    """"reachable", or why not (the steady moves needed, or the small-signal estimate), with the limits."""
    lim = ", ".join(f"[{lo:+.0f}, {hi:+.0f}] %" for lo, hi in zip(*r.limits, strict=True))
    if r.within_limits:
        return "reachable"
    if not r.converged:
        return (
            "not reachable: no steady state of this model meets both targets with these two inputs "
            f"in the physical range (small-signal estimate {_moves(r.inputs, r.linear_moves)}; limits {lim})"
        )
    return f"not reachable: needs {_moves(r.inputs, r.moves)} (limits {lim})"

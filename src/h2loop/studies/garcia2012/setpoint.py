"""Section 4 of García et al. (2012): the set-point tests of the five structures (Figs. 1-4).

Each structure runs its published scenario (a CO reference step, then an H2 reference step;
``reformer.SETPOINT_SCENARIOS``, shortened in quick mode) with three sets of gains: Table 3's, h2loop's SIMC
gains and the optimisation tuner's. :func:`change_metrics` measures each change: settling, overshoot, the
input moves and whether an input is at its limit.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...systems import reformer as ref
from .cases import loop_case
from .cases import refs as scenario_refs
from .model import INPUT_NAMES, OUTPUT_NAMES, Context

__all__ = ["Change", "SetpointTest", "GAIN_SETS", "case", "change_metrics", "measure"]

GAIN_SETS = ("Table 3", "h2loop SIMC", "h2loop optimised")
"""The gains each structure's set-point test runs with, in order."""


@dataclasses.dataclass(frozen=True)
class Change:
    """The response to one set-point change."""

    settling: float
    """Both outputs within ``0.02 |Δr/r|`` of their references for good, from the change [s]; nan: never."""
    overshoot: float
    """In % of the change."""
    moves: dict[str, float]
    """Each manipulated input at the end of the window, in % of nominal."""
    saturated: dict[str, bool]
    """Whether the input ends at its actuator limit."""
    final_error: float
    """The larger relative output error at the end of the window [%]."""
    change: float
    """The reference change [%]."""


@dataclasses.dataclass(frozen=True)
class SetpointTest:
    """One set-point test: the gains, the CO change and the H2 change that follows it."""

    gains: tuple[float, float, float, float]
    co: Change
    h2: Change

    @property
    def settling(self) -> float:
        """The longer of the two settling times (nan if one never settled)."""
        a, b = self.co.settling, self.h2.settling
        return float("nan") if (math.isnan(a) or math.isnan(b)) else max(a, b)

    @property
    def overshoot(self) -> float:
        """The larger of the two overshoots [%]."""
        return max(self.co.overshoot, self.h2.overshoot)


def case(ctx: Context, structure: int, label: str, gains, sc: dict):
    """The set-point test of ``structure`` with the gains named ``label`` (scenario ``sc``)."""
    return loop_case(ctx, f"setpoint S{structure} {label}", structure, gains, sc["duration"], scenario_refs(sc),
                     section=f"section 4: structure {structure}")


def change_metrics(ctx: Context, tr, structure: int, t_change: float, t_end: float, which: int, y0=None,
                   u_nom=None) -> Change:
    """Settling time, overshoot and input moves after a set-point change of loop ``which`` (0 H2, 1 CO).

    Settling: both outputs within ``0.02 |Δr/r|`` (relative) of their references for good, counted from
    the change; overshoot in % of the change; moves of both manipulated inputs in % of nominal at the end
    of the window, with a flag for an input at its limit.
    """
    y0 = ctx.y0 if y0 is None else y0
    u_nom = ctx.u0 if u_nom is None else u_nom
    t = tr.t
    m = (t >= t_change - 1e-9) & (t < t_end - 1e-9)  # up to the next change (exclusive)
    ys = [np.asarray(tr[f"{n} [mol/s]"])[m] for n in OUTPUT_NAMES]
    rs = [np.asarray(tr[ref.column(n)])[m] for n in ref.REFERENCES]
    r_before = float(np.asarray(tr[ref.column(ref.REFERENCES[which])])[np.flatnonzero(t < t_change)[-1]])
    r_after = float(rs[which][-1])
    band = 0.02 * abs(r_after / r_before - 1)
    err = np.max(np.stack([np.abs(y / r - 1) for y, r in zip(ys, rs, strict=True)]), axis=0)
    outside = np.flatnonzero(err > band)
    tt = t[m]
    if outside.size == 0:
        ts = 0.0
    elif outside[-1] == len(tt) - 1:
        ts = float("nan")  # not settled within the window
    else:
        ts = float(tt[outside[-1] + 1] - t_change)
    d = (ys[which] - r_before) / (r_after - r_before)
    over = float(max(0.0, 100 * (np.max(d) - 1)))
    moves, sat = {}, {}
    for n in ref.STRUCTURES[structure]:
        u = np.asarray(tr[ref.column(n)])[m]
        i = INPUT_NAMES.index(n)
        moves[n] = float(100 * (u[-1] / u_nom[i] - 1))
        lo, hi = ref.limits(ctx.params, n)
        lo, hi = lo * u_nom[i] / ctx.u0[i], hi * u_nom[i] / ctx.u0[i]
        sat[n] = bool(u[-1] <= lo * (1 + 1e-9) or u[-1] >= hi * (1 - 1e-9))
    return Change(ts, over, moves, sat, float(100 * np.max(err[-1:])), 100 * (r_after / r_before - 1))


def measure(ctx: Context, tr, structure: int, sc: dict, gains, **kw) -> SetpointTest:
    """The :class:`SetpointTest` of trajectory ``tr`` (``kw``: ``y0``, ``u_nom`` of an operating point)."""
    co = change_metrics(ctx, tr, structure, sc["CO"][0], sc["H2"][0], 1, **kw)
    h2 = change_metrics(ctx, tr, structure, sc["H2"][0], sc["duration"], 0, **kw)
    return SetpointTest(tuple(map(float, gains)), co, h2)

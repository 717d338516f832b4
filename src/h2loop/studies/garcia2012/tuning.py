"""Section 3 of García et al. (2012): the open-loop response, its pure delay, and Ziegler–Nichols tuning.

A +10 % F_E step gives the pure delay (t2% of F_H2, its final value the exact new steady state); +1 % steps of
each manipulated input give FOPDT fits of the paired outputs, tuned by the Ziegler–Nichols reaction curve (the
paper's Table 3 rule, on the tangent fit) and by SIMC (on the least-squares fit; the 'h2loop SIMC' gains).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...analysis import fit_fopdt, simc, ziegler_nichols
from ...analysis.fopdt import FOPDT
from ...analysis.tuning import PIDGains
from ...systems import reformer as ref
from .cases import step_case
from .model import INPUT_NAMES, OUTPUT_NAMES, Context

__all__ = ["Step", "LoopTuning", "Tuning", "delay_case", "step_cases", "step_of", "pure_delay", "tune"]

DELAY_CASE = "step F_E +10 %"


@dataclasses.dataclass(frozen=True)
class Step:
    """An open-loop response: times, F_H2 and F_CO, and the relative size of the step."""

    t: np.ndarray
    h2: np.ndarray
    co: np.ndarray
    rel: float


@dataclasses.dataclass(frozen=True)
class LoopTuning:
    """One loop's FOPDT fits (or why a fit failed) and its ZN and SIMC PI settings (None when unfitted)."""

    input: str
    output: str
    tangent: FOPDT | str
    least_squares: FOPDT | str
    zn: PIDGains | None
    simc: PIDGains | None

    @property
    def pick(self) -> PIDGains:
        """The 'h2loop SIMC' gains of the closed loops: SIMC, else ZN."""
        return self.simc or self.zn


@dataclasses.dataclass(frozen=True)
class Tuning:
    """Both loops of one structure."""

    loop1: LoopTuning
    loop2: LoopTuning

    @property
    def loops(self) -> tuple[LoopTuning, LoopTuning]:
        return (self.loop1, self.loop2)

    @property
    def gains(self) -> tuple[float, float, float, float]:
        """(kp1, ki1, kp2, ki2) of :attr:`LoopTuning.pick`."""
        a, b = self.loop1.pick, self.loop2.pick
        return (a.kp, a.ki, b.kp, b.ki)


def delay_case(ctx: Context, duration: float):
    """The +10 % F_E step whose F_H2 response gives the pure delay."""
    return step_case(ctx, DELAY_CASE, "F_E", 0.10, duration, "section 3: pure delay")


def step_cases(ctx: Context, inputs, duration: float) -> tuple:
    """The +1 % steps of ``inputs`` the tuning fits."""
    return tuple(step_case(ctx, f"step {n} +1 %", n, 0.01, duration, "section 3: open-loop steps") for n in inputs)


def step_of(tr, rel: float) -> Step:
    """The :class:`Step` of an open-loop trajectory."""
    return Step(tr.t, np.asarray(tr["F_H2 [mol/s]"]), np.asarray(tr["F_CO [mol/s]"]), rel)


def pure_delay(ctx: Context, step: Step) -> float:
    """t2% of F_H2 after the +10 % F_E step (linear interpolation between the 1 s samples)."""
    t, h2 = step.t, step.h2
    final = ctx.steady(ctx.u0 * np.array([1.1, 1, 1, 1, 1, 1]))[0, 0]
    frac = (h2 - h2[0]) / (final - h2[0])
    k = int(np.argmax(frac >= 0.02))
    return float(t[k - 1] + (0.02 - frac[k - 1]) * (t[k] - t[k - 1]) / (frac[k] - frac[k - 1]))


def _loop(ctx: Context, loop: int, name: str, step: Step) -> LoopTuning:
    y = (step.h2, step.co)[loop]
    i = INPUT_NAMES.index(name)
    du = ctx.u0[i] * step.rel
    u1 = ctx.u0.copy()
    u1[i] += du
    yf = float(ctx.steady(u1)[0, loop])
    fits = {}
    for method in ("tangent", "least_squares"):
        try:
            fits[method] = fit_fopdt(step.t, y, du, 0.0, y_final=yf, method=method)
        except ValueError as e:  # a response that an FOPDT cannot describe
            fits[method] = str(e)
    zn = ziegler_nichols(fits["tangent"], "PI") if not isinstance(fits["tangent"], str) else None
    fo = fits["least_squares"]
    sm = simc(fo, max(2.0 * fo.dead_time, fo.time_constant / 3)) if not isinstance(fo, str) else None
    return LoopTuning(name, OUTPUT_NAMES[loop], fits["tangent"], fo, zn, sm)


def tune(ctx: Context, structure: int, steps: dict[str, Step]) -> Tuning:
    """ZN reaction-curve and SIMC PI settings of both loops from FOPDT fits of open-loop steps.

    ``steps[input]``: the +1 % step of each input. The FOPDT is fitted (``tangent`` for ZN, as the paper's
    reaction curve; ``least_squares`` for SIMC) to the paired output, its final value the exact new steady
    state. SIMC uses τc = max(2L, T/3): twice the dead time (Skogestad's robust choice, for the loop
    interaction, λ11 ≈ 0.8 in structure 1), and for the slow furnace loops (T ≈ 1400 s) no faster than a
    third of the open-loop time constant, so the temperature moves stay moderate. Gains in absolute SI.
    """
    a, b = ref.STRUCTURES[structure]
    return Tuning(_loop(ctx, 0, a, steps[a]), _loop(ctx, 1, b, steps[b]))

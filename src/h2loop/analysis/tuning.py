"""PI/PID tuning rules and an optimisation tuner.

Gains are returned in the ideal form ``u = Kc (e + (1/Ti) ∫e dt + Td de/dt)`` and converted to the parallel
form of :class:`h2loop.controllers.PID` (``kp = Kc``, ``ki = Kc/Ti``, ``kd = Kc Td``).

Rules, for a process ``K e^{−L s}/(T s + 1)`` (:class:`~h2loop.analysis.FOPDT`):

* Ziegler–Nichols, process reaction curve (Ogata, Modern Control Engineering, Table 8-1; for unit gain
  there, divided by ``K`` here)::

      P:   Kc = T/(K L)
      PI:  Kc = 0.9 T/(K L),  Ti = L/0.3
      PID: Kc = 1.2 T/(K L),  Ti = 2 L,  Td = 0.5 L

* Ziegler–Nichols, ultimate cycle (Ogata Table 8-2), from the ultimate gain ``Ku`` and period ``Pu``::

      P:   Kc = 0.5 Ku
      PI:  Kc = 0.45 Ku, Ti = Pu/1.2
      PID: Kc = 0.6 Ku,  Ti = 0.5 Pu,  Td = 0.125 Pu

* SIMC (Skogestad 2003, eqs. 21-22; default ``τc = L``, "tight control")::

      PI:  Kc = T/(K (τc + L)),  Ti = min(T, 4 (τc + L))

* IMC with a first-order Padé approximation of the delay (Rivera, Morari & Skogestad 1986, Table 1;
  closed-loop time constant ``λ``, recommended ``λ > 0.8 L`` for PID and ``λ > 1.7 L`` for PI)::

      PI:  Kc = (2T + L)/(2 K λ),       Ti = T + L/2
      PID: Kc = (2T + L)/(2 K (λ + L)), Ti = T + L/2,  Td = T L/(2T + L)

:func:`ultimate_gain` finds ``Ku = 1/|G(jω180)|`` and ``Pu = 2π/ω180`` at the first phase crossing of −180°
(the loop ``Kc G`` under proportional control is then marginally stable; python-control's gain margin).
:func:`optimize_pi` minimises a user's simulate-and-score cost, e.g. :func:`ise_plus_effort`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from ..core.errors import H2loopError, ParameterError
from .fopdt import FOPDT
from .metrics import integral

__all__ = ["PIDGains", "ziegler_nichols", "ziegler_nichols_ultimate", "simc", "imc", "ultimate_gain",
           "optimize_pi", "ise_plus_effort", "CONTROLLER_TYPES"]

CONTROLLER_TYPES = ("P", "PI", "PID")


@dataclasses.dataclass(frozen=True)
class PIDGains:
    """Controller settings in ideal form (``kc``, ``ti`` [s], ``td`` [s]); ``ti = inf`` means no integral.

    ``kp``, ``ki``, ``kd`` are the parallel-form gains (``ki = kc/ti`` [1/s], ``kd = kc td`` [s]).
    """

    kc: float
    ti: float = float("inf")
    td: float = 0.0
    rule: str = ""

    def __post_init__(self):
        for name in ("kc", "ti", "td"):
            object.__setattr__(self, name, float(getattr(self, name)))
        if not np.isfinite(self.kc):
            raise ParameterError("kc", self.kc, "a finite controller gain")
        if not self.ti > 0:
            raise ParameterError("ti", self.ti, "an integral time > 0 [s] (inf for no integral action)")
        if not (np.isfinite(self.td) and self.td >= 0):
            raise ParameterError("td", self.td, "a derivative time >= 0 [s]")

    @property
    def kp(self) -> float:
        return self.kc

    @property
    def ki(self) -> float:
        return self.kc / self.ti

    @property
    def kd(self) -> float:
        return self.kc * self.td

    def as_dict(self) -> dict:
        """Ideal and parallel gains with the rule's name."""
        return dict(rule=self.rule, kc=self.kc, ti=self.ti, td=self.td, kp=self.kp, ki=self.ki, kd=self.kd)


def _model(model) -> FOPDT:
    if not isinstance(model, FOPDT):
        raise ParameterError("model", type(model).__name__, "an FOPDT (see fit_fopdt)")
    return model


def _kind(kind, allowed=CONTROLLER_TYPES):
    if kind not in allowed:
        raise ParameterError("kind", kind, " | ".join(allowed))
    return kind


def ziegler_nichols(model: FOPDT, kind: str = "PI") -> PIDGains:
    """Ziegler–Nichols reaction-curve settings (Ogata Table 8-1) of ``kind`` "P", "PI" or "PID"."""
    m = _model(model)
    K, L, T = m.gain, m.dead_time, m.time_constant
    if L <= 0:
        raise ParameterError("dead_time", L, "L > 0 for the Ziegler–Nichols reaction-curve rule")
    a = T / (K * L)
    rule = f"ZN reaction curve {_kind(kind)}"
    return {"P": PIDGains(a, rule=rule), "PI": PIDGains(0.9 * a, L / 0.3, rule=rule),
            "PID": PIDGains(1.2 * a, 2 * L, 0.5 * L, rule=rule)}[kind]


def ziegler_nichols_ultimate(ku: float, pu: float, kind: str = "PI") -> PIDGains:
    """Ziegler–Nichols ultimate-cycle settings (Ogata Table 8-2) from ``Ku`` and ``Pu`` [s]."""
    if not np.isfinite(ku) or ku == 0:
        raise ParameterError("ku", ku, "a finite non-zero ultimate gain")
    if not (np.isfinite(pu) and pu > 0):
        raise ParameterError("pu", pu, "an ultimate period > 0 [s]")
    rule = f"ZN ultimate cycle {_kind(kind)}"
    return {"P": PIDGains(0.5 * ku, rule=rule), "PI": PIDGains(0.45 * ku, pu / 1.2, rule=rule),
            "PID": PIDGains(0.6 * ku, 0.5 * pu, 0.125 * pu, rule=rule)}[kind]


def simc(model: FOPDT, tau_c: float | None = None) -> PIDGains:
    """SIMC PI (Skogestad 2003): ``Kc = T/(K(τc+L))``, ``Ti = min(T, 4(τc+L))``; ``τc`` defaults to ``L``."""
    m = _model(model)
    tc = m.dead_time if tau_c is None else float(tau_c)
    if not (np.isfinite(tc) and tc >= 0) or tc + m.dead_time <= 0:
        raise ParameterError("tau_c", tau_c, "τc >= 0 [s] with τc + L > 0")
    s = tc + m.dead_time
    return PIDGains(m.time_constant / (m.gain * s), min(m.time_constant, 4 * s), rule=f"SIMC PI tau_c={tc:g}")


def imc(model: FOPDT, lam: float, kind: str = "PI") -> PIDGains:
    """IMC PI/PID with a Padé delay (Rivera, Morari & Skogestad 1986, Table 1); ``lam`` = λ > 0 [s]."""
    m = _model(model)
    if not (np.isfinite(lam) and lam > 0):
        raise ParameterError("lam", lam, "a closed-loop time constant λ > 0 [s]")
    K, L, T = m.gain, m.dead_time, m.time_constant
    rule = f"IMC {_kind(kind, ('PI', 'PID'))} lambda={lam:g}"
    if kind == "PI":
        return PIDGains((2 * T + L) / (2 * K * lam), T + L / 2, rule=rule)
    return PIDGains((2 * T + L) / (2 * K * (lam + L)), T + L / 2, T * L / (2 * T + L), rule=rule)


def _response_function(G) -> Callable[[np.ndarray], np.ndarray]:
    """``w -> G(jω)`` of an FOPDT, a SISO LinearSystem/(A, B, C, D), or (num, den[, delay]) polynomials."""
    if isinstance(G, FOPDT):
        return G.frequency_response
    if hasattr(G, "A") and hasattr(G, "frequency_response"):
        if np.shape(G.C)[0] != 1 or np.shape(G.B)[1] != 1:
            raise ParameterError("G", f"{np.shape(G.C)[0]}×{np.shape(G.B)[1]} system",
                                 "a single-input single-output system (select one input and output)")
        return lambda w: G.frequency_response(w)[:, 0, 0]
    if isinstance(G, tuple) and len(G) in (2, 3):
        num, den = np.atleast_1d(np.asarray(G[0], float)), np.atleast_1d(np.asarray(G[1], float))
        delay = float(G[2]) if len(G) == 3 else 0.0
        return lambda w: np.polyval(num, 1j * w) / np.polyval(den, 1j * w) * np.exp(-1j * w * delay)
    raise ParameterError("G", type(G).__name__,
                         "an FOPDT, a SISO LinearSystem, or a tuple (num, den) / (num, den, delay)")


def ultimate_gain(G, w_min: float = 1e-4, w_max: float = 1e4, points: int = 4000) -> tuple[float, float]:
    """Ultimate gain ``Ku`` and period ``Pu`` [s] of a SISO process ``G``.

    ``ω180`` is the lowest frequency in ``[w_min, w_max]`` [rad/s] where the unwrapped phase of ``G(jω)``
    crosses −180° (bracketed on a log grid of ``points``, refined by Brent's method); ``Ku = 1/|G(jω180)|``,
    ``Pu = 2π/ω180``. ``G``: :class:`FOPDT`, SISO ``LinearSystem``, or ``(num, den[, delay])`` polynomial
    coefficients in descending powers of ``s``. A negative process gain gives a negative ``Ku``.
    """
    from scipy.optimize import brentq

    resp = _response_function(G)
    w = np.logspace(np.log10(w_min), np.log10(w_max), int(points))
    g = resp(w)
    sign = np.sign(g[0].real) if g[0].real != 0 else 1.0
    phase = np.unwrap(np.angle(sign * g))
    phase -= 2 * np.pi * np.round(phase[0] / (2 * np.pi))  # start near 0 (steady-state phase of sign·G)
    k = np.flatnonzero(phase <= -np.pi)
    if k.size == 0:
        raise H2loopError(f"the phase of G(jω) does not reach -180° for ω in [{w_min:g}, {w_max:g}] rad/s: "
                          "no ultimate gain (no P gain brings the loop to a sustained oscillation)")
    i = int(k[0])
    if i == 0:
        raise H2loopError(f"the phase of G(jω) is already below -180° at w_min = {w_min:g} rad/s")

    def f(x):
        lw = np.unwrap(np.angle(sign * resp(np.array([w[i - 1], x]))))
        return phase[i - 1] + (lw[1] - lw[0]) + np.pi

    w180 = brentq(f, w[i - 1], w[i], xtol=1e-14, rtol=1e-13)
    return float(sign / abs(resp(np.array([w180]))[0])), float(2 * np.pi / w180)


def ise_plus_effort(t, e, du, weight: float = 0.0) -> float:
    """``ISE + λ ∫ du² dt`` (trapezoidal), ``e`` the control error and ``du`` the input move from nominal."""
    return integral(t, np.square(e)) + float(weight) * integral(t, np.square(du))


def optimize_pi(cost: Callable, x0, *, bounds=None, method: str | None = None, gradient: bool = False,
                options: dict | None = None) -> dict:
    """Minimise ``cost(x)`` over controller gains ``x`` (e.g. ``[kp, ki]``) with scipy.optimize.minimize.

    Parameters
    ----------
    cost : callable
        ``cost(x) -> float``: simulate the loop with gains ``x`` and score it (e.g. :func:`ise_plus_effort`).
        With ``gradient=True`` it must be a JAX-differentiable function of a ``jax.numpy`` array.
    x0 : array_like
        Starting gains (e.g. from :func:`simc`).
    bounds : sequence of (low, high), optional
        Box bounds per gain.
    method : str, optional
        scipy method; default ``"L-BFGS-B"`` with ``gradient`` and ``"Nelder-Mead"`` without.
    gradient : bool
        Use ``jax.value_and_grad(cost)`` for exact gradients.
    options : dict, optional
        Passed to scipy (e.g. ``{"maxiter": 200}``).

    Returns
    -------
    dict
        ``x`` (best gains), ``fun``, ``nit``, ``nfev``, ``success``, ``message``.
    """
    from scipy.optimize import minimize

    x0 = np.asarray(x0, dtype=float).reshape(-1)
    if not np.all(np.isfinite(x0)):
        raise ParameterError("x0", x0.tolist(), "finite starting gains")
    c0 = float(cost(x0))
    if not np.isfinite(c0):
        raise H2loopError(f"optimize_pi: the cost is not finite at x0 = {x0.tolist()} ({c0}); start from "
                          "gains that give a stable loop (e.g. simc or ziegler_nichols settings)")
    if gradient:
        import jax
        import jax.numpy as jnp

        vg = jax.jit(jax.value_and_grad(cost))

        def fun(x):
            v, g = vg(jnp.asarray(x))
            return float(v), np.asarray(g, dtype=float)

        res = minimize(fun, x0, jac=True, bounds=bounds, method=method or "L-BFGS-B", options=options)
    else:
        res = minimize(lambda x: float(cost(x)), x0, bounds=bounds, method=method or "Nelder-Mead",
                       options=options)
    if not np.isfinite(res.fun):
        raise H2loopError(f"optimize_pi: the cost is not finite at the optimum ({res.fun}); the loop is "
                          "probably unstable there: narrow the bounds or start from stable gains")
    return dict(x=np.asarray(res.x), fun=float(res.fun), nit=int(getattr(res, "nit", -1)),
                nfev=int(res.nfev), success=bool(res.success), message=str(res.message))

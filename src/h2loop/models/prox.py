"""Preferential oxidation of CO (PrOx), lumped and algebraic: chain spec §3.3.

Reactions CO + ½O2 → CO2 and H2 + ½O2 → H2O with complete O2 conversion; the oxygen excess
λ = 2 F_O2 / F_CO,in (Kahlich, Gasteiger & Behm 1997), F_O2 = y_O2 F_air. Both oxidations first order in their
fuel species with the same O2 dependence, in plug flow, so dn_CO/dn_H2 = κ n_CO/n_H2; with n_H2 ≫ n_CO the CO
conversion X solves::

    X + b (−ln(1 − X)) = λ,    b = F_H2,in / (κ F_CO,in)

by Newton on s = −ln(1 − X): f(s) = 1 − e^(−s) + b s − λ, f′ = e^(−s) + b, from s₀ = λ/b (f concave and
increasing: monotone convergence), stopping at |Δs| ≤ 1e-15 max(1, s); X = 1 − e^(−s). Outlet::

    CO → (1 − X) F_CO = e^(−s) F_CO,   CO2 += X F_CO,   H2 −= H_ox,   H2O += H_ox,   N2 += (1 − y_O2) F_air
    H_ox = (λ − X) F_CO   (H2 oxidised);   F_CO = 0 ⇒ X = 0, H_ox = 2 F_O2

The integral selectivity is X/λ. κ = 400 (calibrated, spec §3.3): λ = 2 leaves 3.2 ppm dry CO at CO/H2 = 0.02097.
States totalise the H2 oxidised and the air fed [mol] for the balances.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import Variable, variables
from .streams import CO, CO2, H2, H2O, N2, SPECIES, stream_variables

__all__ = ["Prox", "co_conversion", "co_log_slip", "prox_outlet"]

TOL = 1e-15
MAX_ITER = 100


def _newton_step(s, lam, b, xp):
    e = xp.exp(-s)
    ds = (1.0 - e + b * s - lam) / (e + b)
    return s - ds, xp.abs(ds) <= TOL * xp.maximum(1.0, s)


def co_conversion(lam, b, xp=jnp):
    """CO conversion X of ``X + b(−ln(1 − X)) = λ`` (module docstring) for λ ≥ 0, b > 0 (arrays allowed)."""
    return -xp.expm1(-co_log_slip(lam, b, xp))


def co_log_slip(lam, b, xp=jnp):
    """s = −ln(1 − X) of the PrOx equation by Newton (module docstring); ``1 − X = e^(−s)`` without cancellation."""
    s0 = lam / b
    if xp is np:
        s, done = np.asarray(s0, dtype=float), np.zeros(np.shape(s0), dtype=bool)
        for _ in range(MAX_ITER):
            s_new, conv = _newton_step(s, lam, b, np)
            s, done = np.where(done, s, s_new), done | conv
            if np.all(done):
                break
        return s

    def cond(c):
        return (~c[1]) & (c[2] < MAX_ITER)

    def body(c):
        s, _, i = c
        s_new, conv = _newton_step(s, lam, b, jnp)
        return s_new, jnp.all(conv), i + 1

    s, _, _ = jax.lax.while_loop(cond, body, (jnp.asarray(s0, dtype=float), jnp.asarray(False), 0))
    return s


def prox_outlet(flows, air, rate_ratio, oxygen_fraction, xp=jnp):
    """``(gas out, H2 oxidised, λ)`` of inlet ``flows`` (8, ...) [mol/s] and air feed ``air`` [mol/s]."""
    f_o2 = oxygen_fraction * air
    f_co = flows[CO]
    has_co = f_co > 0.0
    safe_co = xp.where(has_co, f_co, 1.0)
    lam = xp.where(has_co, 2.0 * f_o2 / safe_co, 0.0)
    b = xp.where(has_co, flows[H2] / (rate_ratio * safe_co), 1.0)
    s = xp.where(has_co, co_log_slip(lam, b, xp), 0.0)
    x = -xp.expm1(-s)
    h_ox = xp.where(has_co, (lam - x) * f_co, 2.0 * f_o2)
    rows = [flows[i] for i in range(len(SPECIES))]
    rows[CO] = xp.exp(-s) * f_co
    rows[CO2] = rows[CO2] + x * f_co
    rows[H2] = rows[H2] - h_ox
    rows[H2O] = rows[H2O] + h_ox
    rows[N2] = rows[N2] + (1.0 - oxygen_fraction) * air
    return xp.stack(rows), h_ox, lam


class Prox(AbstractPlant):
    """The PrOx reactor (module docstring).

    Parameters
    ----------
    params : mapping
        ``rate_ratio`` κ [-] (> 0) and ``air_oxygen_fraction`` y_O2 [-] in (0, 1), bound from ``plant.prox.*``.

    Inputs: the inlet stream (mol/s per species) and ``air flow`` [mol/s]. Outputs: the outlet stream,
    ``H2 oxidation`` [mol/s], ``lambda`` λ [-] and ``CO dry`` [ppm] (outlet CO per dry outlet gas).
    """

    parameters = (Param("rate_ratio", "-"), Param("air_oxygen_fraction", "-"))
    params: dict
    states: tuple = eqx.field(static=True, default=variables(
        ("H2 oxidised", "mol", "∫H_ox dt"), ("air fed", "mol", "∫F_air dt")))
    inputs: tuple = eqx.field(static=True, default=stream_variables()
                              + (Variable("air flow", "mol/s", "air fed to the PrOx F_air"),))
    outputs: tuple = eqx.field(static=True, default=stream_variables() + variables(
        ("H2 oxidation", "mol/s", "H2 oxidised H_ox"), ("lambda", "-", "oxygen excess 2 F_O2 / F_CO"),
        ("CO dry", "ppm dry", "outlet CO per dry outlet gas")))

    def __init__(self, params):
        k, y = float(params["rate_ratio"]), float(params["air_oxygen_fraction"])
        if not (np.isfinite(k) and k > 0):
            raise ParameterError("plant.prox.rate_ratio", k, "(0, inf)")
        if not 0.0 < y < 1.0:
            raise ParameterError("plant.prox.air_oxygen_fraction", y, "(0, 1)")
        self.params = {"rate_ratio": k, "air_oxygen_fraction": y}

    def feedthrough(self):
        names = tuple(v.name for v in self.inputs)
        return {v.name: names for v in self.outputs}

    def f(self, t, x, u, p):
        _, h_ox, _ = prox_outlet(u[:8], u[8], p["rate_ratio"], p["air_oxygen_fraction"])
        return jnp.stack([h_ox, u[8]])

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        gas, h_ox, lam = prox_outlet(u[:8], u[8], p["rate_ratio"], p["air_oxygen_fraction"], xp)
        dry = sum(gas[i] for i in range(len(SPECIES)) if i != H2O)
        ppm = 1e6 * gas[CO] / xp.where(dry > 0.0, dry, 1.0)
        return xp.concatenate([gas, xp.stack([h_ox, lam, ppm])])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)

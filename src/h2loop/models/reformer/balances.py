"""Node balances of the method-of-lines reformer (spec §6, §7), shared by the plant and the steady state.

At node k of stage s (backward difference ``∂φ/∂z ≈ (φ_k − φ_{k−1})/Δz_s``, every term evaluated at node k):

- species [mol s⁻¹ m⁻¹]: ``b_i = A R_i − (F_i,k − F_i,k−1)/Δz``, with ``R_i = Σ_j ν_ij r_j``;
- energy [W m⁻³]: ``b_T = −(Σ_i F_i Cp_i / A)(T_k − T_k−1)/Δz + Σ_j (−ΔH_j) r_j + U a_w (T_F,s − T_k)``;

and the dynamics are ``dF_i/dt = v b_i`` (``v = Q/(εA)``, ``Q = ΣF⁺ R T/P``) and ``dT/dt = b_T / Ĉ`` with
``Ĉ = ε (P/RT)(Σ y_i Cp_i − R) + f_solid ρ_b c_s``. Negative flows are clipped inside the rates and in Q, y
and Ĉ (``F⁺ = where(F < 0, 0, F)``, derivative 1 at 0); transport and the Cp flux use the raw F. Rates and
properties are evaluated at ``clip(T, 400 K, 900 K)``. A = πD²/4, a_w = 4/D.
"""

from __future__ import annotations

import jax.numpy as jnp

from .kinetics import rates
from .thermo import NU, cp, reaction_enthalpy

__all__ = ["node_balances", "T_CLIP"]

T_CLIP = (400.0, 900.0)
"""Validity range of rates and properties [K] (spec §4); the clip is inactive in every reference run."""


def _production(r):
    """``R_i = Σ_j ν_ij r_j`` (..., 7), summed over the nonzero ν only (no matrix product: see :mod:`.thermo`)."""
    rows = []
    for nu in NU:
        terms = [r[..., j] if n == 1 else -r[..., j] if n == -1 else n * r[..., j] for j, n in enumerate(nu) if n]
        total = terms[0]
        for t in terms[1:]:
            total = total + t
        rows.append(total)
    return jnp.stack(rows, axis=-1)


def node_balances(F, T, F_up, T_up, dz, T_F, k_ref, E, p):
    """Balances of a batch of nodes.

    Parameters
    ----------
    F : array (..., 7)
        Molar flows at the nodes [mol/s] (global species order).
    T : array (...)
        Node temperatures [K].
    F_up, T_up : arrays like F and T
        The upstream values (node k−1, or the stage inlet).
    dz : array (...) or float
        Node spacing Δz_s [m].
    T_F : array (...) or float
        Furnace temperature of the node's stage [K].
    k_ref, E : array (..., 4) or (4,)
        The stage's rate constants at ``T_ref`` and activation energies [J/mol].
    p : dict
        Plant parameters (:data:`~.parameters.PARAMETERS`: ``pressure``, ``gas_constant``, ``tube_diameter``,
        ``open_fraction``, ``bulk_density``, ``solid_heat_capacity``, ``solid_fraction``, ``wall_heat_transfer``,
        ``T_ref``).

    Returns
    -------
    b_F : array (..., 7)
        Species balances [mol s⁻¹ m⁻¹].
    b_T : array (...)
        Energy balance [W m⁻³].
    v : array (...)
        Interstitial velocity [m/s].
    C_hat : array (...)
        Volumetric heat capacity [J m⁻³ K⁻¹].
    """
    P, R, D = p["pressure"], p["gas_constant"], p["tube_diameter"]
    A = jnp.pi * D**2 / 4.0
    Fp = jnp.where(F < 0, 0.0, F)
    Ftot = jnp.sum(Fp, axis=-1)
    y = Fp / Ftot[..., None]
    Tc = jnp.clip(T, *T_CLIP)
    r = rates(y * (P / 1e5), Tc, k_ref, E, p["T_ref"], R)
    Ri = _production(r)
    dz = jnp.asarray(dz)
    b_F = A * Ri - (F - F_up) / dz[..., None]
    cpv = cp(Tc)
    flux = jnp.sum(F * cpv, axis=-1) / A
    heat = jnp.sum(-reaction_enthalpy(Tc) * r, axis=-1)
    b_T = -flux * (T - T_up) / dz + heat + p["wall_heat_transfer"] * (4.0 / D) * (T_F - T)
    eps = p["open_fraction"]
    v = Ftot * R * T / P / (eps * A)
    solid = p["solid_fraction"] * p["bulk_density"] * p["solid_heat_capacity"]
    C_hat = eps * (P / (R * Tc)) * (jnp.sum(y * cpv, axis=-1) - R) + solid
    return b_F, b_T, v, C_hat

"""Rate laws of the three catalytic stages (spec §4).

Reactions: R1 C2H5OH ⇌ CH3CHO + H2; R2 CH3CHO + 3H2O → 2CO2 + 5H2; R3 CH3CHO → CH4 + CO;
R4 CO + H2O ⇌ CO2 + H2. Rates per m³ of reactor [mol m⁻³ s⁻¹], partial pressures in bar:

- ``r1 = k1 (p_E − p_A p_H2 / K1(T))``
- ``r2 = k2 p_A p_W``
- ``r3 = k3 p_A``
- ``r4 = k4 (p_CO p_W − p_CO2 p_H2 / K4(T))``

Arrhenius about ``T_ref``: ``k_j(T) = k_j^ref exp[−(E_j/R)(1/T − 1/T_ref)]``. A stage's catalyst is its row of
``k_ref`` (zero: the reaction is absent on that catalyst). The reference values (spec §4 table; calibrated
ones bold there) live in the parameter set ``garcia2012``.
"""

from __future__ import annotations

import jax.numpy as jnp

from .thermo import equilibrium_constant

__all__ = ["arrhenius", "rates"]


def arrhenius(T, k_ref, E, T_ref, R):
    """Rate constants ``k_j(T)`` (shape ``T.shape + (4,)``) from ``k_ref`` and ``E`` [J/mol] (shape (4,))."""
    T = jnp.asarray(T)[..., None]
    return k_ref * jnp.exp(-(E / R) * (1.0 / T - 1.0 / T_ref))


def rates(p_bar, T, k_ref, E, T_ref, R):
    """Reaction rates r1..r4 [mol m⁻³ s⁻¹] (spec §4).

    Parameters
    ----------
    p_bar : array, shape (..., 7)
        Partial pressures in the global species order [bar].
    T : array, shape (...)
        Temperature [K] (already clipped to the validity range by the caller).
    k_ref : array, shape (4,)
        Rate constants at ``T_ref`` of this stage's catalyst (units per rate law, spec §4).
    E : array, shape (4,)
        Activation energies [J/mol].
    T_ref, R : float
        Arrhenius centring temperature [K]; gas constant [J/mol/K].
    """
    k = arrhenius(T, k_ref, E, T_ref, R)
    K = equilibrium_constant(T, R, (0, 3))  # R2 and R3 are irreversible
    pE, pA, pW, pH2, pCO, pCO2 = (p_bar[..., i] for i in range(6))
    r1 = k[..., 0] * (pE - pA * pH2 / K[..., 0])
    r2 = k[..., 1] * pA * pW
    r3 = k[..., 2] * pA
    r4 = k[..., 3] * (pCO * pW - pCO2 * pH2 / K[..., 1])
    return jnp.stack([r1, r2, r3, r4], axis=-1)

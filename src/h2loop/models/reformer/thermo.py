"""Ideal-gas thermodynamics of the seven reformer species: Cp polynomials, h, s, reaction ΔH and K(T).

Species order everywhere (the global order of the reformer spec §7): EtOH, AcH, H2O, H2, CO, CO2, CH4.

- ``Cp_i(T) = a + bT + cT² + dT³ + eT⁴``  [J mol⁻¹ K⁻¹]  (spec §5, from the group's public code S4/S5)
- ``h_i(T) = ΔHf_i + ∫_298.15^T Cp_i dT``  [J mol⁻¹]
- ``s_i(T) = (ΔHf_i − ΔGf_i)/298.15 + ∫_298.15^T Cp_i/T dT``  [J mol⁻¹ K⁻¹]
- ``ΔH_j = Σ_i ν_ij h_i``, ``ΔG_j = Σ_i ν_ij (h_i − T s_i)``, ``K_j = exp(−ΔG_j / (R T))`` with partial
  pressures in bar (spec §5). All integrals are closed-form polynomials, so every function is a pure
  ``jax.numpy`` expression (jit/vmap/grad-able).

The reformer's right-hand side evaluates Cp, ΔH_j and K_j at every node on every call, so these three are
written for it: Cp in Horner form, and ΔH_j, ΔG_j from each reaction's own polynomial, whose coefficients
Δa_j = Σ_i ν_ij a_i are summed once (:data:`REACTION_CP`): ``ΔH_j(T) = ΔH_j(T0) + ∫_T0^T Δcp_j dT`` and
``ΔS_j(T) = ΔS_j(T0) + ∫_T0^T Δcp_j/T dT``. It is the same algebra as summing the species' h and s (they
agree to rounding, 1e-13 relative in K over 400-900 K), without the small matrix products, which XLA's CPU
backend runs as separate library calls (the chain's reformer RHS: 11 → 8 µs).
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

__all__ = [
    "SPECIES",
    "NU",
    "ATOMS",
    "CP_COEFFS",
    "HF298",
    "GF298",
    "T0",
    "cp",
    "enthalpy",
    "entropy",
    "reaction_enthalpy",
    "equilibrium_constant",
]

SPECIES = ("EtOH", "AcH", "H2O", "H2", "CO", "CO2", "CH4")
"""Species names in the global order."""

T0 = 298.15
"""Reference temperature of the formation data [K]."""

CP_COEFFS = np.array(
    [
        [1.7690e1, 1.4953e-1, 8.9481e-5, -1.9738e-7, 8.3175e-11],
        [2.4528e1, 7.6013e-2, 1.3625e-4, -1.9994e-7, 7.5955e-11],
        [3.4047e1, -9.6506e-3, 3.2998e-5, -2.0447e-8, 4.3023e-12],
        [1.7639e1, 6.7005e-2, -1.3148e-4, 1.0588e-7, -2.9180e-11],
        [2.9006e1, 2.4923e-3, -1.8644e-5, 4.7989e-8, -2.8726e-11],
        [1.9022e1, 7.9629e-2, -7.3706e-5, 3.7457e-8, -8.1330e-12],
        [3.8387e1, -7.3663e-2, 2.9098e-4, -2.6384e-7, 8.0067e-11],
    ]
)
"""Cp polynomial coefficients (a, b, c, d, e) per species, spec §5 table [J/mol/K, T in K]."""

HF298 = np.array([-234.95, -166.20, -241.826, 0.0, -110.525, -393.509, -74.873]) * 1e3
"""Standard enthalpies of formation at 298.15 K [J/mol] (spec §5, NIST-JANAF/CRC)."""

GF298 = np.array([-167.85, -133.00, -228.582, 0.0, -137.168, -394.359, -50.768]) * 1e3
"""Standard Gibbs energies of formation at 298.15 K [J/mol] (spec §5)."""

NU = np.array(
    [
        [-1, 0, 0, 0],
        [1, -1, -1, 0],
        [0, -3, 0, -1],
        [1, 5, 0, 1],
        [0, 0, 1, -1],
        [0, 2, 0, 1],
        [0, 0, 1, 0],
    ],
    dtype=float,
)
"""Stoichiometric matrix ν (7 species × 4 reactions R1..R4), spec §4."""

ATOMS = np.array(
    [
        [2, 2, 0, 0, 1, 1, 1],  # C
        [6, 4, 2, 2, 0, 0, 4],  # H
        [1, 1, 1, 0, 1, 2, 0],  # O
    ],
    dtype=float,
)
"""Atoms (C, H, O) per molecule of each species; ``ATOMS @ NU == 0`` (every reaction balanced)."""


def cp(T):
    """Heat capacities ``Cp_i(T)`` [J/mol/K], shape ``T.shape + (7,)`` (Horner form)."""
    T = jnp.asarray(T)[..., None]
    a, b, c, d, e = (jnp.asarray(CP_COEFFS[:, i]) for i in range(5))
    return a + T * (b + T * (c + T * (d + T * e)))


def _int_cp(T):
    # ∫ Cp dT antiderivative: a T + b T²/2 + c T³/3 + d T⁴/4 + e T⁵/5
    T = jnp.asarray(T)
    P = jnp.stack([T, T**2 / 2, T**3 / 3, T**4 / 4, T**5 / 5], axis=-1)
    return P @ jnp.asarray(CP_COEFFS).T


def _int_cp_over_t(T):
    # ∫ Cp/T dT antiderivative: a ln T + b T + c T²/2 + d T³/3 + e T⁴/4
    T = jnp.asarray(T)
    P = jnp.stack([jnp.log(T), T, T**2 / 2, T**3 / 3, T**4 / 4], axis=-1)
    return P @ jnp.asarray(CP_COEFFS).T


def enthalpy(T):
    """Species enthalpies on the formation basis, ``h_i(T)`` [J/mol], shape ``T.shape + (7,)``."""
    return jnp.asarray(HF298) + _int_cp(T) - _int_cp(T0)


def entropy(T):
    """Species entropies ``s_i(T)`` [J/mol/K] (formation basis, spec §5), shape ``T.shape + (7,)``."""
    return jnp.asarray((HF298 - GF298) / T0) + _int_cp_over_t(T) - _int_cp_over_t(T0)


REACTION_CP = NU.T @ CP_COEFFS
"""Δa_j = Σ_i ν_ij (a, b, c, d, e)_i: the heat-capacity polynomial of each reaction R1..R4, shape (4, 5)."""
_K = np.arange(1, 6)
_H0 = NU.T @ HF298 - np.sum(REACTION_CP * T0**_K / _K, axis=1)
_S0 = NU.T @ ((HF298 - GF298) / T0) - (REACTION_CP[:, 0] * np.log(T0)
                                        + np.sum(REACTION_CP[:, 1:] * T0 ** _K[:-1] / _K[:-1], axis=1))


def _reaction_h(T, j):
    """``ΔH_j(T)`` [J/mol] of reaction ``j`` (Horner form of ``_H0 + Σ_k Δa_jk T^(k+1) / (k+1)``)."""
    a, b, c, d, e = REACTION_CP[j]
    return _H0[j] + T * (a + T * (b / 2 + T * (c / 3 + T * (d / 4 + T * (e / 5)))))


def _reaction_s(T, log_t, j):
    """``ΔS_j(T)`` [J/mol/K] of reaction ``j`` (``_S0 + Δa ln T + Σ_k≥1 Δa_jk T^k / k``)."""
    a, b, c, d, e = REACTION_CP[j]
    return _S0[j] + a * log_t + T * (b + T * (c / 2 + T * (d / 3 + T * (e / 4))))


def reaction_enthalpy(T):
    """``ΔH_j(T) = Σ_i ν_ij h_i(T)`` of R1..R4 [J/mol], shape ``T.shape + (4,)``."""
    T = jnp.asarray(T)
    return jnp.stack([_reaction_h(T, j) for j in range(4)], axis=-1)


def equilibrium_constant(T, R=8.314462618, reactions=(0, 1, 2, 3)):
    """``K_j(T) = exp(−ΔG_j / (R T))`` (partial pressures in bar), shape ``T.shape + (len(reactions),)``.

    Parameters
    ----------
    T : array_like
        Temperature [K].
    R : float
        Gas constant [J/mol/K].
    reactions : tuple of int
        Which of R1..R4 (0-based), default all four.
    """
    T = jnp.asarray(T)
    log_t = jnp.log(T)
    dg = [_reaction_h(T, j) - T * _reaction_s(T, log_t, j) for j in reactions]
    return jnp.exp(-jnp.stack(dg, axis=-1) / (R * T[..., None]))

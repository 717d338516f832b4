"""The reformer's declared parameters (keys under ``plant.``, SI units) and the arrays its equations use.

The plant's ``params`` pytree is exactly this declaration (PyBaMM's ``Parameter`` list; :mod:`h2loop.core.declare`):
one leaf per parameter-set key, named by its key, so one number has one name from the file to the equation.
The per-stage constants are stacked where the equations need them (:func:`stage_constants`), the nominal inputs
by :func:`nominal_inputs`; both are exact (no arithmetic).
"""

from __future__ import annotations

import jax.numpy as jnp

from ...core.declare import Param

__all__ = ["PARAMETERS", "STAGES", "INPUT_NAMES", "stage_constants", "nominal_inputs", "SHAPES"]

STAGES = ("S1", "S2", "S3")
INPUT_NAMES = ("F_E", "F_W", "T_in", "T_F1", "T_F2", "T_F3")
_INPUT_UNITS = ("mol/s", "mol/s", "K", "K", "K", "K")

PARAMETERS = (
    Param("pressure", "Pa"),  # reactor pressure P
    Param("gas_constant", "J/mol/K"),  # R
    Param("tube_diameter", "m"),  # D (A = πD²/4, a_w = 4/D)
    Param("stage_length", "m"),  # lengths of S1, S2, S3, shape (3,)
    Param("open_fraction", "-"),  # ε
    Param("bulk_density", "kg/m^3"),  # ρ_b
    Param("solid_heat_capacity", "J/kg/K"),  # c_s
    Param("solid_fraction", "-"),  # f_solid
    Param("wall_heat_transfer", "W/m^2/K"),  # U
    Param("T_ref", "K"),  # Arrhenius centring
    *(Param(f"k_ref.{s}", "mol/m^3/s/bar^n") for s in STAGES),  # rate constants of R1..R4, shape (4,)
    *(Param(f"E.{s}", "J/mol") for s in STAGES),  # activation energies of R1..R4, shape (4,)
    *(Param(f"nominal.{n}", u) for n, u in zip(INPUT_NAMES, _INPUT_UNITS, strict=True)),
)
"""What the plant reads under ``plant.`` (the ``garcia2012`` set gives each with its source)."""

SHAPES = {"stage_length": (3,), **{f"k_ref.{s}": (4,) for s in STAGES}, **{f"E.{s}": (4,) for s in STAGES}}
"""Array shapes of the non-scalar parameters (all others are scalars)."""


def stage_constants(p):
    """``(L, k_ref, E)``: stage lengths (3,) [m], rate constants (3, 4) and activation energies (3, 4) [J/mol]."""
    L = jnp.asarray(p["stage_length"])
    return L, jnp.stack([p["k_ref"][s] for s in STAGES]), jnp.stack([p["E"][s] for s in STAGES])


def nominal_inputs(p):
    """The nominal inputs ``(F_E, F_W, T_in, T_F1, T_F2, T_F3)`` (6,) in SI units."""
    return jnp.stack([jnp.asarray(p["nominal"][n], dtype=float) for n in INPUT_NAMES])

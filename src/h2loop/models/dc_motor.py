"""Brushed DC hub motor behind a one-quadrant DC/DC converter (Hung & Lim 2020, eqs. 9-10).

Armature circuit and torque balance, SI units::

    L_a di_a/dt = U_a − R_a i_a − K_b ω_m                              (9)
    T_m = K_b i_a⁺ − B_1 ω_m − J dω_m/dt,   i_a⁺ = max(i_a, 0)         (10)

with ``K_t = K_b`` [V·s/rad = N·m/A]. The converter is a one-quadrant chopper of voltage ratio ``d`` and
constant efficiency ``η_dc`` fed by the stack, ``U_a = d V_s`` and ``V_s I_st η_dc = U_a i_a⁺``, so
``I_st = d i_a⁺ / η_dc``. The current cannot reverse (no regeneration): ``di_a/dt := 0`` whenever
``i_a ≤ 0`` and ``U_a ≤ K_b ω_m`` (the freewheeling diode blocks), and fixed-step integrators also project
``i_a ← max(i_a, 0)`` after each step (:func:`clamp_current`). The diode state occurs only when the back-EMF
exceeds what the stack can supply (few cells).

A motor is a mapping with the keys of ``plant.motor.*``: ``back_emf_constant`` (K_b), ``resistance``
(R_a), ``inductance`` (L_a), ``inertia`` (J), ``viscous_friction`` (B_1).

Reference: Yildiz (2012), Electrical equivalent circuit based modeling of DC motors (the paper's ref. 18).
"""

from __future__ import annotations

from collections.abc import Mapping

import jax.numpy as jnp

from ..core.errors import ParameterError

__all__ = ["MOTOR_KEYS", "check_motor", "armature_current_rate", "electromagnetic_torque", "hub_torque",
           "stack_current", "clamp_current"]

MOTOR_KEYS = ("back_emf_constant", "resistance", "inductance", "inertia", "viscous_friction")
_POSITIVE = ("back_emf_constant", "resistance", "inductance")


def check_motor(motor: Mapping) -> dict:
    """Validate a motor mapping (K_b, R_a, L_a > 0; J, B_1 ≥ 0); return it as floats.

    Raises
    ------
    ParameterError
        Naming ``plant.motor.<key>``, its value and the valid range.
    """
    out = {}
    for key in MOTOR_KEYS:
        if key not in motor:
            raise ParameterError(f"plant.motor.{key}", None, "a number (the key is missing)")
        v = float(motor[key])
        lo_ok = v > 0 if key in _POSITIVE else v >= 0
        if not (lo_ok and v < float("inf")):
            raise ParameterError(f"plant.motor.{key}", v, "(0, inf)" if key in _POSITIVE else "[0, inf)")
        out[key] = v
    return out


def armature_current_rate(i_a, u_a, omega, motor, xp=jnp):
    """di_a/dt [A/s] of eq. 9 with the one-quadrant rule (0 while the diode blocks).

    Parameters
    ----------
    i_a : array
        Armature current [A].
    u_a : array
        Terminal voltage ``d V_s`` [V].
    omega : array
        Rotor speed ω_m [rad/s] (the hub: ``v / R_w``).
    motor : mapping
        ``plant.motor.*`` values.
    """
    emf = motor["back_emf_constant"] * omega
    rate = (u_a - motor["resistance"] * i_a - emf) * (1.0 / motor["inductance"])
    return xp.where((i_a <= 0.0) & (u_a <= emf), 0.0, rate)


def electromagnetic_torque(i_a, motor, xp=jnp):
    """``K_b i_a⁺`` [N·m] (eq. 10, no reverse torque through the one-quadrant converter)."""
    return motor["back_emf_constant"] * xp.maximum(i_a, 0.0)


def hub_torque(i_a, omega, domega_dt, motor, xp=jnp):
    """Net motor torque at the hub ``T_m = K_b i_a⁺ − B_1 ω_m − J dω_m/dt`` [N·m] (eq. 10)."""
    return (electromagnetic_torque(i_a, motor, xp) - motor["viscous_friction"] * omega
            - motor["inertia"] * domega_dt)


def stack_current(d, i_a, converter_efficiency, xp=jnp):
    """Stack current drawn by the converter ``I_st = d i_a⁺ / η_dc`` [A] (power balance)."""
    return d * xp.maximum(i_a, 0.0) * (1.0 / converter_efficiency)


def clamp_current(i_a):
    """The post-step projection ``max(i_a, 0)`` of fixed-step integrators."""
    return jnp.maximum(i_a, 0.0)

"""The brushed DC hub motor as a component: armature voltage and rotor speed in, torques out.

Hung & Lim (2020), eqs. 9-10 (:mod:`h2loop.models.dc_motor` holds the equations)::

    L_a di_a/dt = U_a − R_a i_a − K_b ω         (0 while the freewheeling diode blocks)
    T_e = K_b i_a⁺,   T_f = B_1 ω,   T_m = T_e − T_f − J dω/dt

State ``armature current`` [A] (projected to ≥ 0 after each fixed step); inputs ``armature voltage`` [V],
``angular speed`` [rad/s] and ``angular acceleration`` [rad/s²] (read only by the net torque ``T_m``); outputs
``electromagnetic torque`` T_e, ``friction torque`` T_f (what drives the wheel: the rotor inertia J belongs to
the vehicle's effective mass) and ``motor torque`` T_m [N m].
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.declare import Param
from ..core.plant import AbstractPlant
from ..core.variable import variables
from . import dc_motor as eqs

__all__ = ["HubMotor", "MOTOR_PARAMETERS"]

MOTOR_PARAMETERS = (Param("back_emf_constant", "V s/rad"), Param("resistance", "Ohm"), Param("inductance", "H"),
                    Param("inertia", "kg m^2"), Param("viscous_friction", "N m s/rad"))


class HubMotor(AbstractPlant):
    """The motor (module docstring); ``params`` the ``plant.motor.*`` values, checked by
    :func:`~h2loop.models.dc_motor.check_motor`."""

    parameters = MOTOR_PARAMETERS
    elementwise_inputs = True
    params: dict
    states: tuple = eqx.field(static=True, default=variables(("armature current", "A", "armature current i_a")))
    inputs: tuple = eqx.field(static=True, default=variables(
        ("armature voltage", "V", "terminal voltage U_a"), ("angular speed", "rad/s", "rotor speed ω"),
        ("angular acceleration", "rad/s^2", "dω/dt")))
    outputs: tuple = eqx.field(static=True, default=variables(
        ("electromagnetic torque", "N m", "K_b i_a⁺"), ("friction torque", "N m", "B_1 ω"),
        ("motor torque", "N m", "net hub torque T_m = K_b i_a⁺ − B_1 ω − J dω/dt")))

    def __init__(self, params):
        self.params = eqs.check_motor(params)

    def feedthrough(self):
        return {"friction torque": ("angular speed",),
                "motor torque": ("angular speed", "angular acceleration")}

    def f(self, t, x, u, p):
        """``di_a/dt`` of eq. 9 with the one-quadrant rule."""
        return jnp.stack([eqs.armature_current_rate(x[0], u[0], u[1], p)])

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        i_a, omega = x[0], u[1]
        return xp.stack([eqs.electromagnetic_torque(i_a, p, xp), p["viscous_friction"] * omega,
                         eqs.hub_torque(i_a, omega, u[2], p, xp)])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)

    def constrain(self, x, p):
        """``i_a ← max(i_a, 0)`` (one-quadrant converter)."""
        return x.at[0].set(eqs.clamp_current(x[0]))

"""The bicycle with its rider: longitudinal dynamics, pedalling and the road, as a component.

Hung & Lim (2020), eqs. 1-8 and 11, completed by the reference specification of ``hung2020``
(docs/models/bicycle.md). States ``(x, v, θ)``: distance [m], ground speed [m/s], crank angle from horizontal
[rad]. Inputs: road ``grade`` G = tan α [-] and the hub motor's ``electromagnetic torque`` K_b i_a⁺ and
``friction torque`` B_1 ω [N m].

Drivetrain and rider (eqs. 6-8): the hub motor turns with the wheel, ``ω = v / R_w``; the crank turns once per
γ wheel turns, ``dθ/dt = ω / γ``; both legs push ``F_h`` on their down-strokes, so the crank torque is
``τ_c = L_c F_h |cos θ|`` and the rider torque at the wheel ``T_r = τ_c / γ``. Longitudinal dynamics, with
``M = M_b + M_r`` and the rotor inertia ``J`` of the hub motor in the effective mass::

    (M + J/R_w²) dv/dt = (T_r + T_e − T_f)/R_w − F_s − F_w − F_r
    F_s = M g G                        (2)
    F_w = ½ ρ C_dA (v + v_w)|v + v_w|  (3)
    F_r = M g C_r / √(1 + G²)          (4)  (cos α with G = tan α)
    F_p = M dv/dt + F_s + F_w + F_r    (5), (11)

Outputs: ``wheel speed`` ω [rad/s] and ``angular acceleration`` dω/dt [rad/s²] (what the motor turns at),
acceleration, propulsion force, the three resistances, rider and crank torque.

``Bicycle(params, wind_input=True)`` adds a fourth input, the head ``wind speed`` w [m/s] along a route
(hybrid.md §6.1): the drag then uses ``v + (v_w + w)`` in (3), ``v_w`` = ``plant.air.wind_speed``.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core import fastmath
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables

__all__ = ["Bicycle", "BICYCLE_PARAMETERS"]

BICYCLE_PARAMETERS = (
    Param("bike.mass", "kg"), Param("bike.wheel_radius", "m"), Param("bike.crank_length", "m"),
    Param("bike.gear_ratio", "-"), Param("bike.drag_area", "m^2"), Param("bike.rolling_coefficient", "-"),
    Param("rider.mass", "kg"), Param("rider.pedal_force", "N"),
    Param("air.density", "kg/m^3"), Param("air.wind_speed", "m/s"),
    Param("constants.gravity", "m/s^2"),
    Param("motor_inertia", "kg m^2", key="plant.motor.inertia"),
)
"""What the bicycle reads, relative to ``plant.`` (the motor's rotor inertia by its own key)."""


_INPUTS = variables(
    ("grade", "-", "road grade G = tan α"), ("electromagnetic torque", "N m", "motor torque K_b i_a⁺"),
    ("friction torque", "N m", "motor friction B_1 ω"))
_WIND = variables(("wind speed", "m/s", "head wind w(x_n) along the route"))


class Bicycle(AbstractPlant):
    """The bicycle with rider (module docstring); ``params`` nested as :data:`BICYCLE_PARAMETERS` bind them."""

    parameters = BICYCLE_PARAMETERS
    elementwise_inputs = True
    params: dict
    states: tuple = eqx.field(static=True, default=variables(
        ("distance", "m", "distance travelled x"), ("speed", "m/s", "ground speed v"),
        ("crank angle", "rad", "crank angle θ from horizontal")))
    inputs: tuple = eqx.field(static=True, default=_INPUTS)
    outputs: tuple = eqx.field(static=True, default=variables(
        ("wheel speed", "rad/s", "ω = v / R_w"), ("angular acceleration", "rad/s^2", "dω/dt"),
        ("acceleration", "m/s^2"), ("propulsion force", "N", "F_p = M dv/dt + F_s + F_w + F_r"),
        ("slope force", "N"), ("wind force", "N"), ("rolling force", "N"), ("rider torque", "N m"),
        ("crank torque", "N m")))

    wind_input: bool = eqx.field(static=True, default=False)

    def __init__(self, params, wind_input: bool = False):
        self.wind_input = bool(wind_input)
        if self.wind_input:
            self.inputs = _INPUTS + _WIND
        p = {g: {k: float(v) for k, v in params[g].items()} for g in ("bike", "rider", "air", "constants")}
        p["motor_inertia"] = float(params["motor_inertia"])
        for key in ("mass", "wheel_radius", "gear_ratio"):
            if not p["bike"][key] > 0:
                raise ParameterError(f"plant.bike.{key}", p["bike"][key], "(0, inf)")
        self.params = p

    def feedthrough(self):
        drive = ("grade", "electromagnetic torque", "friction torque") + (("wind speed",) if self.wind_input else ())
        out = {"angular acceleration": drive, "acceleration": drive, "propulsion force": drive,
               "slope force": ("grade",), "rolling force": ("grade",)}
        return out | ({"wind force": ("wind speed",)} if self.wind_input else {})

    def terms(self, x, u, p, xp=jnp) -> dict:
        """Every quantity at ``(x, u)`` (arrays of samples allowed; ``xp`` = ``numpy`` for logged samples)."""
        bike, c = p["bike"], p["constants"]
        v, theta = x[1], x[2]
        grade, t_e, t_f = u[0], u[1], u[2]
        inv_rw = 1.0 / bike["wheel_radius"]  # divisions by parameters become loop-invariant reciprocals
        omega = v * inv_rw
        cos = fastmath.cos if xp is jnp else xp.cos
        tau_c = bike["crank_length"] * p["rider"]["pedal_force"] * xp.abs(cos(theta))
        inv_gamma = 1.0 / bike["gear_ratio"]
        t_r = tau_c * inv_gamma
        m = bike["mass"] + p["rider"]["mass"]
        mg = m * c["gravity"]
        f_s = mg * grade
        f_r = mg * bike["rolling_coefficient"] / xp.sqrt(1.0 + grade * grade)
        v_rel = v + (p["air"]["wind_speed"] + u[3] if self.wind_input else p["air"]["wind_speed"])
        f_w = 0.5 * p["air"]["density"] * bike["drag_area"] * v_rel * xp.abs(v_rel)
        drive = (t_r + t_e - t_f) * inv_rw
        inv_m_eff = 1.0 / (m + p["motor_inertia"] * inv_rw * inv_rw)
        dv = (drive - f_s - f_w - f_r) * inv_m_eff
        return {"speed": v, "wheel speed": omega, "theta rate": omega * inv_gamma, "acceleration": dv,
                "angular acceleration": dv * inv_rw, "propulsion force": m * dv + f_s + f_w + f_r,
                "slope force": f_s, "wind force": f_w, "rolling force": f_r, "rider torque": t_r,
                "crank torque": tau_c}

    def f(self, t, x, u, p):
        """``(dx/dt, dv/dt, dθ/dt)``."""
        q = self.terms(x, u, p)
        return jnp.stack([q["speed"], q["acceleration"], q["theta rate"]])

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        q = self.terms(x, u, p, xp)
        return xp.stack([q[v.name] for v in self.outputs])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)

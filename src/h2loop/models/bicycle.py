"""Fuel-cell powered pedal-assist bicycle (PAB): longitudinal dynamics, rider, hub motor and PEM stack.

Hung & Lim (2020), eqs. 1-21, completed by the reference specification of the ``hung2020`` parameter set.

States ``x = (x, v, i_a, θ, E_fc, n_H2)``: distance [m], ground speed [m/s], armature current [A], crank
angle from horizontal [rad], stack electrical energy ∫P_fc dt [J], hydrogen consumed [mol].
Inputs ``u = (d, G)``: converter voltage ratio [-] (written by the PAS/PI controller) and grade tan α [-].

Drivetrain and rider (eqs. 6-8): the hub motor turns with the wheel, ``ω_m = v / R_w``; the crank turns once
per γ wheel turns, ``dθ/dt = ω_m / γ``; both legs push ``F_h`` on their down-strokes, so the crank torque is
``τ_c = L_c F_h |cos θ|`` and the rider torque at the wheel ``T_r = τ_c / γ``.

Electrical path (eqs. 9-10, 19): ``I_st = d i_a⁺ / η_dc``, ``V_s = k V_cell(I_st / A_cell)`` (clamped
polarisation, :func:`~h2loop.models.pem_stack.cell_voltage_rhs`), ``U_a = d V_s``, one-quadrant armature
current (:mod:`~h2loop.models.dc_motor`).

Longitudinal dynamics (eqs. 1-5, 11), with ``M = M_b + M_r``::

    (M + J/R_w²) dv/dt = (T_r + K_b i_a⁺ − B_1 ω_m)/R_w − F_s − F_w − F_r
    F_s = M g G                        (2)
    F_w = ½ ρ C_dA (v + v_w)|v + v_w|  (3)
    F_r = M g C_r / √(1 + G²)          (4)  (cos α with G = tan α)
    F_p = (T_r + T_m)/R_w = M dv/dt + F_s + F_w + F_r   (5), (11)

plus ``dE_fc/dt = V_s I_st`` and ``dn_H2/dt = k I_st / (2F)`` (eq. 20). After every fixed step the armature
current is projected to ``i_a ≥ 0`` (:meth:`Bicycle.constrain`).
"""

from __future__ import annotations

from collections.abc import Mapping

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core import fastmath
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import Variable, variables
from . import dc_motor as motor_eqs
from . import pem_stack as stack_eqs

__all__ = ["Bicycle", "GROUPS", "ALL_OUTPUTS", "LEAN_OUTPUTS", "nest_values", "output_columns"]

# "hydrogen flow" and "air flow" each appear twice (lpm at supply conditions, SLPM at 0 °C / 1 atm): the
# labels differ, so both are trajectory columns; in a controller's measurement dict (keyed by name) the SLPM
# value wins.
ALL_OUTPUTS = tuple(Variable(*v) for v in (
    ("stack voltage", "V"), ("stack current", "A"), ("stack power", "W"), ("propulsion force", "N"),
    ("armature voltage", "V"), ("motor torque", "N m"), ("rider torque", "N m"), ("crank torque", "N m"),
    ("cell voltage", "V"), ("current density", "A/cm^2"), ("stack efficiency", "-"),
    ("hydrogen consumption", "mol/s"), ("hydrogen flow", "lpm"), ("hydrogen flow", "SLPM"),
    ("air flow", "lpm"), ("air flow", "SLPM"), ("acceleration", "m/s^2"),
    ("slope force", "N"), ("wind force", "N"), ("rolling force", "N"),
))
"""Every output the plant can compute (:meth:`Bicycle.terms`), in this order."""
LEAN_OUTPUTS = ALL_OUTPUTS[:1]
"""Only the stack voltage, which the PAS/PI controller measures: the fast choice inside the engine; the
other outputs are then computed afterwards from the logged states and inputs (:func:`output_columns`)."""

GROUPS = {
    "constants": ("gas_constant", "faraday", "gravity"),
    "air": ("density", "wind_speed"),
    "bike": ("mass", "wheel_radius", "crank_length", "gear_ratio", "drag_area", "rolling_coefficient"),
    "rider": ("mass", "pedal_force"),
    "motor": motor_eqs.MOTOR_KEYS,
    "converter": ("efficiency",),
    "stack": stack_eqs.STACK_KEYS,
}
"""The plant's parameter groups and keys (``plant.<group>.<key>`` in a parameter set)."""


def nest_values(flat: Mapping[str, float], prefix: str = "plant.") -> dict:
    """``{"plant.stack.cells": 40, ...}`` → ``{"stack": {"cells": 40.0}, ...}``, every key of :data:`GROUPS`.

    Raises
    ------
    ParameterError
        For a missing key.
    """
    out = {}
    for group, keys in GROUPS.items():
        out[group] = {}
        for key in keys:
            name = f"{prefix}{group}.{key}"
            if name not in flat:
                raise ParameterError(name, None, "a number (the key is missing from the parameter set)")
            out[group][key] = float(flat[name])
    return out


class Bicycle(AbstractPlant):
    """The PAB plant (module docstring) with parameters nested by group (see :func:`nest_values`).

    Parameters
    ----------
    params : mapping
        ``{"constants", "air", "bike", "rider", "motor", "converter", "stack"}`` → ``{key: value}``; the
        stack and motor groups are validated by :func:`~h2loop.models.pem_stack.check_stack` and
        :func:`~h2loop.models.dc_motor.check_motor`.
    outputs : sequence of str, optional
        Labels or names of the outputs :meth:`g` returns (default: all of :data:`ALL_OUTPUTS`). Every output
        is a pure function of ``(t, x, u)``, so a run with :data:`LEAN_OUTPUTS` followed by
        :func:`output_columns` gives the same columns as a run with all outputs, and runs faster (each
        logged output costs the engine a little every tick).
    """

    params: dict
    states: tuple = eqx.field(static=True, default=variables(
        ("distance", "m", "distance travelled x"),
        ("speed", "m/s", "ground speed v"),
        ("armature current", "A", "motor armature current i_a"),
        ("crank angle", "rad", "crank angle θ from horizontal"),
        ("stack energy", "J", "stack electrical energy ∫P_fc dt"),
        ("hydrogen used", "mol", "hydrogen consumed n_H2"),
    ))
    inputs: tuple = eqx.field(static=True, default=variables(
        ("converter ratio", "-", "DC/DC voltage ratio d = U_a / V_s"),
        ("grade", "-", "road grade G = tan α"),
    ))
    outputs: tuple = eqx.field(static=True)

    def __init__(self, params: Mapping, outputs=None):
        missing = [g for g in GROUPS if g not in params]
        if missing:
            raise ParameterError("plant", sorted(params), f"groups {list(GROUPS)} (missing {missing})")
        nested = {g: {k: float(params[g][k]) for k in GROUPS[g] if k in params[g]} for g in GROUPS}
        for g in GROUPS:
            for k in GROUPS[g]:
                if k not in nested[g]:
                    raise ParameterError(f"plant.{g}.{k}", None, "a number (the key is missing)")
        stack_eqs.check_stack(nested["stack"])
        motor_eqs.check_motor(nested["motor"])
        for key in ("mass", "wheel_radius", "gear_ratio"):
            if not nested["bike"][key] > 0:
                raise ParameterError(f"plant.bike.{key}", nested["bike"][key], "(0, inf)")
        if not 0 < nested["converter"]["efficiency"] <= 1:
            raise ParameterError("plant.converter.efficiency", nested["converter"]["efficiency"], "(0, 1]")
        self.params = nested
        if outputs is None:
            self.outputs = ALL_OUTPUTS
        else:
            chosen = []
            for o in outputs:
                o = o.label if isinstance(o, Variable) else o
                hits = [v for v in ALL_OUTPUTS if o == v.label] or [v for v in ALL_OUTPUTS if o == v.name]
                if not hits:
                    raise ParameterError("outputs", o, "labels of ALL_OUTPUTS, e.g. 'stack power [W]'")
                chosen.append(hits[0])
            self.outputs = tuple(chosen)

    # -- the equations --------------------------------------------------------------------------------
    def terms(self, t, x, u, p, xp=jnp) -> dict:
        """Every intermediate quantity of the model at ``(t, x, u)``, SI units, by name.

        ``x[i]`` and ``u[i]`` may be arrays of samples; ``xp`` is the array namespace (``jax.numpy``, or
        ``numpy`` for :func:`output_columns`).
        """
        c, bike, motor, s = p["constants"], p["bike"], p["motor"], p["stack"]
        sp = {**s, "gas_constant": c["gas_constant"], "faraday": c["faraday"]}
        v, i_a, theta = x[1], x[2], x[3]
        d, grade = u[0], u[1]
        r_w = bike["wheel_radius"]
        inv_rw = 1.0 / r_w  # divisions by parameters become loop-invariant reciprocals
        omega = v * inv_rw
        i_pos = xp.maximum(i_a, 0.0)
        i_st = motor_eqs.stack_current(d, i_a, p["converter"]["efficiency"], xp)
        j = i_st * (1.0 / s["cell_area"])
        v_cell = stack_eqs.cell_voltage_rhs(j, sp, xp)
        v_s = s["cells"] * v_cell
        u_a = d * v_s
        di_a = motor_eqs.armature_current_rate(i_a, u_a, omega, motor, xp)
        cos = fastmath.cos if xp is jnp else xp.cos
        tau_c = bike["crank_length"] * p["rider"]["pedal_force"] * xp.abs(cos(theta))
        inv_gamma = 1.0 / bike["gear_ratio"]
        t_r = tau_c * inv_gamma
        m = bike["mass"] + p["rider"]["mass"]
        mg = m * c["gravity"]
        f_s = mg * grade
        f_r = mg * bike["rolling_coefficient"] / xp.sqrt(1.0 + grade * grade)
        v_rel = v + p["air"]["wind_speed"]
        f_w = 0.5 * p["air"]["density"] * bike["drag_area"] * v_rel * xp.abs(v_rel)
        drive = (t_r + motor["back_emf_constant"] * i_pos - motor["viscous_friction"] * omega) * inv_rw
        inv_m_eff = 1.0 / (m + motor["inertia"] * inv_rw * inv_rw)
        dv = (drive - f_s - f_w - f_r) * inv_m_eff
        n_h2 = stack_eqs.hydrogen_consumption(i_st, s["cells"], c["faraday"])
        return {
            "speed": v, "omega": omega, "i_pos": i_pos, "di_a": di_a, "theta_rate": omega * inv_gamma,
            "stack current": i_st, "current density": j, "cell voltage": v_cell, "stack voltage": v_s,
            "stack power": v_s * i_st, "armature voltage": u_a, "crank torque": tau_c, "rider torque": t_r,
            "motor torque": motor_eqs.hub_torque(i_a, omega, dv * inv_rw, motor, xp),
            "acceleration": dv, "propulsion force": m * dv + f_s + f_w + f_r,
            "slope force": f_s, "wind force": f_w, "rolling force": f_r, "hydrogen consumption": n_h2,
            "hydrogen flow [lpm]": stack_eqs.hydrogen_flow_lpm(i_st, sp),
            "hydrogen flow [SLPM]": stack_eqs.standard_flow_slpm(n_h2, c["gas_constant"]),
            "air flow [lpm]": stack_eqs.air_flow_lpm(i_st, sp),
            "air flow [SLPM]": stack_eqs.standard_flow_slpm(
                stack_eqs.oxygen_consumption(i_st, s["cells"], c["faraday"]) / s["oxygen_fraction"],
                c["gas_constant"]),
            "stack efficiency": v_cell / s["lhv_voltage"],
        }

    def f(self, t, x, u, p):
        """``(dx/dt, dv/dt, di_a/dt, dθ/dt, dE_fc/dt, dn_H2/dt)``."""
        q = self.terms(t, x, u, p)
        return jnp.stack([q["speed"], q["acceleration"], q["di_a"], q["theta_rate"], q["stack power"],
                          q["hydrogen consumption"]])

    def g(self, t, x, u, p):
        """The outputs in the order of :attr:`outputs`."""
        return _select(self.terms(t, x, u, p), self.outputs)

    def constrain(self, x, p):
        """One-quadrant converter: ``i_a ← max(i_a, 0)`` after each fixed step."""
        return x.at[2].set(motor_eqs.clamp_current(x[2]))


def _select(q, outputs):
    return jnp.stack([q[v.label] if v.label in q else q[v.name] for v in outputs])


def output_columns(plant: Bicycle, columns: Mapping, params=None) -> dict:
    """Every output of :data:`ALL_OUTPUTS` evaluated on logged samples, as ``{label: array}``.

    The same equations as :meth:`Bicycle.terms` evaluated with numpy (nothing to compile; the C library's
    ``log`` and ``cos``, as in a single run).

    Parameters
    ----------
    plant : Bicycle
    columns : mapping of label to array
        A trajectory's columns: ``time [s]``, the states and the inputs (shape ``(n,)``, or ``(N, n)`` for a
        batch of ``N`` designs).
    params : pytree, optional
        The plant parameters of the run (with a leading axis of ``N`` for a batch); default ``plant.params``.
    """
    t = np.asarray(columns["time [s]"], dtype=float)
    x = np.stack([np.asarray(columns[v.label], dtype=float) for v in plant.states])
    u = np.stack([np.asarray(columns[v.label], dtype=float) for v in plant.inputs])
    p = plant.params if params is None else params
    p = jax.tree_util.tree_map(lambda a: np.asarray(a, dtype=float), p)
    if t.ndim == 2:  # per-design parameters against (design, sample) columns
        p = jax.tree_util.tree_map(lambda a: np.reshape(a, (-1, 1)) if np.ndim(a) else a, p)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # NaN rows of failed designs
        q = plant.terms(t, x, u, p, xp=np)
    out = {}
    for v in ALL_OUTPUTS:
        a = np.asarray(q[v.label] if v.label in q else q[v.name], dtype=float)
        out[v.label] = a if a.shape == t.shape else np.broadcast_to(a, t.shape).copy()
    return out

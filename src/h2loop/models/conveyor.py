"""Mini conveyor driven by a 12 V, 5.5 A DC motor: seed 001's identified model and its electro-mechanical
plant.

Seed 001 (Maghfiroh et al. 2020, "Hybrid fuzzy-PID like optimal control to reduce energy consumption", eq. 1)
identifies, from voltage-to-speed data with MATLAB's System Identification Toolbox,

    x⁺ = [[0.9, 0.04], [1, 0]] x + [1, 0]ᵀ u,     y = [1, 0] x        (y: speed [rpm], u: voltage [V])

**Interpretation.** Read as continuous time the eigenvalues are 0.9424 and -0.0424: unstable, and the DC gain
``-C A⁻¹ B = 0`` (the realisation has a zero at s = 0), so no voltage would hold any speed. Read as discrete
time
(``x_{k+1} = A x_k + B u_k``) it is stable, ``G(z) = z / (z² - 0.9 z - 0.04)``, with DC gain
``1 / (1 - 0.9 - 0.04) = 16.67 rpm/V``: 12 V gives exactly 200 rpm, the paper's high set point. The second
state
is the previous speed (``x2_{k+1} = x1_k``), an ARX model ``y_{k+1} = 0.9 y_k + 0.04 y_{k-1} + u_k``.

**Sample time.** At 200 rpm the steady input is the 12 V limit, so every controller saturates and the speed
follows the open-loop step response, which enters the 2 % band after 67 samples. Table 1's 200 rpm settling
times (PID 30 s, fuzzy-PID 34 s) therefore give ``Ts ≈ 30/67 = 0.45 s`` to ``0.51 s``. At 100 rpm the PID
(Kp = 0.3, Ki = 0.386 /s, Kd = 0.042 s, parallel, sampled at Ts) settles in 16 s for Ts = 0.5 s (published
19 s) and in 11.7 s for Ts = 0.45 s; the LQR gain settles in 6.5 s for Ts = 0.5 s (published 5 s). A least-
squares fit of the PID and 100 rpm LQR settling times puts Ts in [0.475, 0.5] s; h2loop takes **Ts = 0.5 s**.

**Plant used in simulation.** A 2-state discrete map with det A = -0.04 < 0 reverses orientation, so it is
the sampling of no 2-state continuous flow (the pole at -0.0424 has no real continuous counterpart). It
carries
4.3 % of the response and decays within one sample. The engine needs continuous dynamics and energy needs
current, so the simulated plant is a DC motor (armature resistance ``R``, torque/back-EMF constant ``k``, all
referred to the conveyor shaft, armature inductance neglected: L/R ≪ Ts) whose ZOH sampling keeps eq. (1)'s
DC gain and dominant pole exactly:

    i = (u - k ω) / R                                      armature current [A], u = clip(u_cmd, 0, 12) [V]
    (J + m r²) dω/dt = k i - b ω - μ m g r tanh(ω/ω_ε)     shaft speed ω [rad/s], load mass m [kg]
    dE/dt = u i                                            electrical energy drawn [J]
    dE⁺/dt = u i⁺,  i⁺ = max(i, 0)                          the same without crediting regeneration [J]

with ``k / (R b + k²) = 200 rpm / 12 V`` and ``J R / (R b + k²) = -Ts / ln(0.94244) = 8.43 s``. Assumptions
(stated in ``params/maghfiroh2020.toml``): 5.5 A is the stall current at 12 V (``R = 12/5.5 Ω``); the
no-load current at 200 rpm is 3.14 A (the mean power that makes Table 1's PID energy at 200 rpm, 2264 J, over
a
60 s test), which fixes ``k``; the staged loads (2, 2.75, 3 kg total on the belt) add belt friction
``μ m g r`` (μ = 0.1, drum radius r = 0.025 m) and inertia ``m r²``. Electrical power ``u i`` is negative when
the motor regenerates (u below the back-EMF): ``energy`` credits it, ``energy without regeneration`` does not
(a driver that cannot return current to its supply).
"""

from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables

__all__ = ["IDENTIFIED_A", "IDENTIFIED_B", "IDENTIFIED_C", "identified_step", "ConveyorPlant",
           "CalibratedConveyor", "CONVEYOR_PARAMETERS", "motor_constants", "RPM_PER_RAD_S"]

IDENTIFIED_A = np.array([[0.9, 0.04], [1.0, 0.0]])
IDENTIFIED_B = np.array([[1.0], [0.0]])
IDENTIFIED_C = np.array([[1.0, 0.0]])
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
G_STD = 9.80665


def identified_step(u, n) -> np.ndarray:
    """Speed samples [rpm] of eq. (1) read in discrete time, from rest, under inputs ``u`` (scalar or n
    values)."""
    u = np.broadcast_to(np.asarray(u, dtype=float), (n,))
    x = np.zeros(2)
    ys = []
    for k in range(n):
        ys.append(x[0])
        x = IDENTIFIED_A @ x + IDENTIFIED_B[:, 0] * u[k]
    return np.array(ys)


def motor_constants(dc_gain_rpm_per_v, time_constant, stall_current, voltage, no_load_current, xp=None):
    """``(R, k, b, J)`` of the shaft-referred motor with the given steady gain, time constant and currents.

    ``R = V / I_stall``; ``k`` from ``I_nl = (V - k ω_nl) / R`` at ``ω_nl = G V``; ``b`` from ``G = k/(R b +
    k²)``;
    ``J`` from ``τ = J R / (R b + k²)``. With ``xp`` (``jax.numpy``) the same arithmetic on arrays or tracers,
    unchecked (the check runs once on the numbers, when a plant is built).
    """
    G = dc_gain_rpm_per_v / RPM_PER_RAD_S
    R = voltage / stall_current
    k = (voltage - R * no_load_current) / (G * voltage)
    b = (k / G - k * k) / R
    J = time_constant * (R * b + k * k) / R
    if xp is not None:
        return R, k, b, J
    for name, v in (("R", R), ("k", k), ("b", b), ("J", J)):
        if not (v > 0 and math.isfinite(v)):
            raise ParameterError(f"motor constant {name}", v, "(0, inf): check stall and no-load currents")
    return R, k, b, J


class ConveyorPlant(AbstractPlant):
    """The shaft-referred DC-motor conveyor (equations in the module docstring).

    Parameters
    ----------
    resistance : float
        Armature resistance R [Ω].
    motor_constant : float
        Torque and back-EMF constant k [N·m/A = V·s/rad], shaft-referred.
    viscous_friction : float
        b [N·m·s/rad].
    inertia : float
        J [kg·m²], shaft-referred, without load.
    drum_radius : float
        r [m].
    belt_friction : float
        μ of the load on the belt [-].
    v_min, v_max : float
        Driver output range [V] (0-12 V).
    speed_eps : float
        ω_ε [rad/s] of the smooth sign of the load friction.
    """

    params: dict
    states: tuple = eqx.field(static=True, default=variables(("shaft speed", "rad/s"), ("energy", "J"),
                                                                 ("energy without regeneration", "J")))
    inputs: tuple = eqx.field(static=True, default=variables(("voltage", "V"), ("load mass", "kg")))
    outputs: tuple = eqx.field(static=True, default=variables(
        ("speed", "rpm"), ("current", "A"), ("electrical power", "W"), ("applied voltage", "V")))

    def __init__(self, resistance, motor_constant, viscous_friction, inertia, *, drum_radius=0.025,
                 belt_friction=0.1, v_min=0.0, v_max=12.0, speed_eps=0.05):
        vals = dict(R=resistance, k=motor_constant, b=viscous_friction, J=inertia, r=drum_radius,
                    mu=belt_friction, v_min=v_min, v_max=v_max, w_eps=speed_eps)
        for name, v in vals.items():
            if not math.isfinite(float(v)):
                raise ParameterError(name, v, "a finite number")
        for name in ("R", "k", "J", "r", "w_eps"):
            if not vals[name] > 0:
                raise ParameterError(name, vals[name], "(0, inf)")
        for name in ("b", "mu"):
            if not vals[name] >= 0:
                raise ParameterError(name, vals[name], "[0, inf)")
        if not v_min < v_max:
            raise ParameterError("v_min", v_min, f"below v_max = {v_max}")
        self.params = {k_: jnp.asarray(float(v)) for k_, v in vals.items()}

    @staticmethod
    def current(x, u, p):
        """Armature current [A] and the applied (saturated) voltage [V]."""
        return _current(x, u, p)

    def f(self, t, x, u, p):
        return _f(x, u, p)

    def g(self, t, x, u, p):
        return _g(x, u, p)


def _current(x, u, p):
    v = jnp.clip(u[0], p["v_min"], p["v_max"])
    return (v - p["k"] * x[0]) / p["R"], v


def _f(x, u, p):
    i, v = _current(x, u, p)
    m = jnp.maximum(u[1], 0.0)
    load = p["mu"] * m * G_STD * p["r"] * jnp.tanh(x[0] / p["w_eps"])
    dw = (p["k"] * i - p["b"] * x[0] - load) / (p["J"] + m * p["r"] ** 2)
    return jnp.stack([dw, v * i, v * jnp.maximum(i, 0.0)])


def _g(x, u, p):
    i, v = _current(x, u, p)
    return jnp.stack([x[0] * RPM_PER_RAD_S, i, v * i, v])


CONVEYOR_PARAMETERS = (
    Param("identified.dc_gain", "rpm/V"), Param("identified.dominant_pole", "-"), Param("motor.voltage", "V"),
    Param("motor.stall_current", "A"), Param("motor.no_load_current", "A"), Param("drum_radius", "m"),
    Param("belt_friction", "-"),
)
"""What :class:`CalibratedConveyor` reads under ``plant.``: eq. (1)'s DC gain and dominant pole, the motor's
rated voltage, stall and no-load currents, the drum radius and the belt friction."""


class CalibratedConveyor(AbstractPlant):
    """The conveyor of :class:`ConveyorPlant` with its motor constants computed from the identified model.

    ``params`` is the declaration :data:`CONVEYOR_PARAMETERS` (nested: ``identified``, ``motor``,
    ``drum_radius``, ``belt_friction``); :meth:`constants` derives ``R, k, b, J`` from it inside the equations
    (:func:`motor_constants` with ``τ = -T_s / ln(dominant pole)``), so a design of any declared key is a
    number of the built plant. The driver range is ``[0, motor.voltage]``.

    Parameters
    ----------
    params : mapping
        The declared parameters, e.g. ``bind(CONVEYOR_PARAMETERS, params.load("maghfiroh2020"), "plant")``.
    sample_time : float
        T_s [s] of the identification (the controller's sample time), static.
    speed_eps : float
        ω_ε [rad/s] of the smooth sign of the load friction.

    Raises
    ------
    ParameterError
        When the motor constants of ``params`` are not all positive (checked once, on the numbers).
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    speed_eps: float = eqx.field(static=True)
    states: tuple = eqx.field(static=True, default=ConveyorPlant.states)
    inputs: tuple = eqx.field(static=True, default=ConveyorPlant.inputs)
    outputs: tuple = eqx.field(static=True, default=ConveyorPlant.outputs)

    parameters = CONVEYOR_PARAMETERS

    def __init__(self, params, sample_time, speed_eps=0.05):
        if not (isinstance(sample_time, int | float) and 0 < sample_time < math.inf):
            raise ParameterError("controller.sample_time", sample_time, "(0, inf) s")
        self.sample_time, self.speed_eps = float(sample_time), float(speed_eps)
        self.params = {g: ({k: jnp.asarray(float(v)) for k, v in val.items()} if isinstance(val, dict)
                           else jnp.asarray(float(val))) for g, val in params.items()}
        ident, motor = params["identified"], params["motor"]
        pole = float(ident["dominant_pole"])
        if not 0.0 < pole < 1.0:
            raise ParameterError("plant.identified.dominant_pole", pole, "(0, 1)")
        R, k, b, J = motor_constants(float(ident["dc_gain"]), -self.sample_time / math.log(pole),
                                     float(motor["stall_current"]), float(motor["voltage"]),
                                     float(motor["no_load_current"]))  # raises for a non-positive constant
        ConveyorPlant(R, k, b, J, drum_radius=float(params["drum_radius"]),  # the range checks
                      belt_friction=float(params["belt_friction"]), v_min=0.0, v_max=float(motor["voltage"]),
                      speed_eps=self.speed_eps)

    def constants(self, p, xp=jnp) -> dict:
        """The physical constants of :class:`ConveyorPlant` (``R, k, b, J, r, mu, v_min, v_max, w_eps``)."""
        ident, motor = p["identified"], p["motor"]
        tau = -self.sample_time / xp.log(ident["dominant_pole"])
        R, k, b, J = motor_constants(ident["dc_gain"], tau, motor["stall_current"], motor["voltage"],
                                     motor["no_load_current"], xp=xp)
        return {"R": R, "k": k, "b": b, "J": J, "r": p["drum_radius"], "mu": p["belt_friction"],
                "v_min": 0.0 * motor["voltage"], "v_max": motor["voltage"], "w_eps": self.speed_eps}

    def f(self, t, x, u, p):
        return _f(x, u, self.constants(p))

    def g(self, t, x, u, p):
        return _g(x, u, self.constants(p))

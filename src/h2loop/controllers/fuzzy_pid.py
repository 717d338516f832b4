"""Hybrid fuzzy-PID "like optimal control" (seed 001, Maghfiroh et al. 2020, section 2.3, Fig. 3-4, eq. 4).

An ideal-form PID (eq. 4, ``u = Kp [e + K_I ∫e dt + K_D de/dt]``, the discrete law of
:func:`~h2loop.controllers.pid.pid_law`) whose proportional gain is set at every tick by a Mamdani FIS with
inputs the normalised error and the normalised electrical power and output the normalised gain:

    E = e / e_scale,   P = p_el / p_scale,   Kp_n = FIS(E, P),   Kp = kp_min + (kp_max - kp_min) Kp_n

Error plays the role of LQR's Q and power that of R (the paper's "like optimal control"). ``p_el`` is the
measured electrical power (measured, as every measurement, with the input held from the previous tick).
The FIS defaults to the specified 25-rule system (:func:`kp_scheduler`, shipped as
``params/maghfiroh2020_kp.fis``): error terms NB..PB on [-1, 1], power VMN..VMX and gain VSM..VB on [0, 1],
six
equal segments with breakpoints ``m / 6.0``, open shoulders, min/max, 1001-sample centroid.

Scaling of seed 001's system (``params/maghfiroh2020.toml``): ``e_scale = 50 rpm``, ``p_scale = 132 W``
(twice 12 V · 5.5 A; both chosen on a grid as the least energy at ISE within 1 % of the PID),
``Kp = 0.6 Kp_n`` so that the medium gain (Kp_n = 0.5) is the published PID's Kp = 0.3, with
``K_I = Ki/Kp = 0.386/0.3`` and ``K_D = Kd/Kp = 0.042/0.3`` fixed: at Kp = 0.3 the controller is the PID.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.controller import AbstractController
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.variable import Variable
from .fuzzy import MamdaniFIS
from .pid import ANTIWINDUP, pid_law
from .units import ratio

__all__ = ["FuzzyPID", "kp_scheduler", "KP_RULES"]

_E = ("NB", "NS", "ZE", "PS", "PB")
_P = ("VMN", "MN", "MED", "MX", "VMX")
_K = ("VSM", "SM", "MDM", "B", "VB")
KP_RULES = (  # rows: power term, columns: error term (Fig. 4(b), as printed)
    ("VSM", "VSM", "MDM", "B", "VB"),
    ("SM", "SM", "MDM", "B", "B"),
    ("VSM", "SM", "MDM", "SM", "VB"),
    ("SM", "SM", "MDM", "SM", "SM"),
    ("VSM", "SM", "MDM", "SM", "VSM"),
)


def _partition(names, lo6, span6):
    """Five terms on six equal segments: shoulders ``linzmf``/``linsmf`` and three ``trimf``, u = m / 6.0."""
    u = [(lo6 + k * span6) / 6.0 for k in range(7)]
    return [(names[0], "linzmf", (u[1], u[2]))] + \
           [(names[j], "trimf", (u[j], u[j + 1], u[j + 2])) for j in (1, 2, 3)] + \
           [(names[4], "linsmf", (u[4], u[5]))]


def kp_scheduler(n_samples=1001) -> MamdaniFIS:
    """The specified Kp scheduler: 25 rules of Fig. 4(b), memberships of the reference specification."""
    rules = [f"IF error IS {_E[j]} AND power IS {_P[i]} THEN kp IS {KP_RULES[i][j]}"
             for i in range(5) for j in range(5)]
    return MamdaniFIS([("error", (-1.0, 1.0), _partition(_E, -6, 2)),
                       ("power", (0.0, 1.0), _partition(_P, 0, 1))],
                      ("kp", (0.0, 1.0), _partition(_K, 0, 1)), rules, n_samples=n_samples,
                      name="maghfiroh2020_kp")


class FuzzyPID(AbstractController):
    """Ideal PID with the fuzzy Kp scheduler (equations in the module docstring).

    Parameters
    ----------
    measurement, reference : str
        Controlled measurement and set-point signal.
    power : str
        Measured electrical power (a plant output) fed to the FIS.
    output : str or Variable
        Written signal (the motor voltage).
    sample_time : float
        Ts [s].
    fis : MamdaniFIS, optional
        Two inputs (error, power), one output on [0, 1]; default :func:`kp_scheduler`.
    kp_min, kp_max : float
        Map of the normalised gain to Kp.
    ki, kd : float
        K_I [1/s] and K_D [s] of the ideal form.
    e_scale, p_scale : float
        Error [unit of the measurement] and power [W] mapped to 1.
    tf : float
        Derivative filter time constant [s].
    u_min, u_max : float
        Output limits.
    antiwindup : {"clamping", "backcalc", "none"}
    measurement_unit, power_unit : str
        Units of the measurement and of the power input, for the units of the declared parameters
        (:attr:`parameters`: ``kp_min``, ``kp_max`` [output/measurement], ``ki`` [1/s], ``kd`` [s],
        ``e_scale`` [measurement], ``p_scale`` [power], ``tf`` [s], ``u_min``, ``u_max`` [output]).
    """

    params: dict
    fis: MamdaniFIS
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    measurement: str = eqx.field(static=True)
    reference: str = eqx.field(static=True)
    power: str = eqx.field(static=True)
    antiwindup: str = eqx.field(static=True)
    parameters: tuple = eqx.field(static=True)

    def __init__(self, measurement, reference, power, output, sample_time, fis=None, *, kp_min=0.0,
                 kp_max=0.6, ki=0.386 / 0.3, kd=0.042 / 0.3, e_scale=100.0, p_scale=66.0, tf=0.0,
                 u_min=0.0, u_max=12.0, antiwindup="clamping", measurement_unit="-", power_unit="W"):
        if not sample_time > 0:
            raise ParameterError("sample_time", sample_time, "(0, inf) s")
        for name, v in (("e_scale", e_scale), ("p_scale", p_scale)):
            if not v > 0:
                raise ParameterError(name, v, "(0, inf)")
        if not u_min < u_max:
            raise ParameterError("u_min", u_min, f"below u_max = {u_max}")
        if antiwindup not in ANTIWINDUP:
            raise ParameterError("antiwindup", antiwindup, "one of " + ", ".join(ANTIWINDUP))
        self.fis = kp_scheduler() if fis is None else fis
        if len(self.fis.inputs) != 2:
            raise ParameterError("fis inputs", self.fis.input_names, "two inputs (error, power)")
        self.params = {k: jnp.asarray(float(v)) for k, v in dict(
            kp_min=kp_min, kp_max=kp_max, ki=ki, kd=kd, e_scale=e_scale, p_scale=p_scale, tf=tf, u0=0.0,
            u_min=u_min, u_max=u_max, tt=1.0).items()}
        self.sample_time = float(sample_time)
        self.outputs = (output if isinstance(output, Variable) else Variable(output),)
        self.measurement, self.reference, self.power = measurement, reference, power
        self.antiwindup = antiwindup
        u, y = self.outputs[0].unit, measurement_unit
        self.parameters = (Param("kp_min", ratio(u, y)), Param("kp_max", ratio(u, y)), Param("ki", "1/s"),
                           Param("kd", "s"), Param("e_scale", ratio(y, "-")), Param("p_scale", ratio(power_unit, "-")),
                           Param("tf", "s"), Param("u_min", ratio(u, "-")), Param("u_max", ratio(u, "-")))

    def tracks(self) -> dict:
        return {self.reference: self.measurement}

    def init(self, p):
        z = jnp.zeros(())
        return (z, z, z, jnp.zeros((), dtype=bool))

    def gain(self, e, power, p):
        """Kp for error ``e`` and power ``power``."""
        kn = self.fis(e / p["e_scale"], power / p["p_scale"])
        return p["kp_min"] + (p["kp_max"] - p["kp_min"]) * kn

    def step(self, t, y, r, state, p):
        e = r[self.reference] - y[self.measurement]
        law = dict(p, kp=self.gain(e, y[self.power], p))
        u, _, state = pid_law(e, state, law, self.sample_time, "ideal", self.antiwindup)
        return {self.outputs[0].name: u}, state

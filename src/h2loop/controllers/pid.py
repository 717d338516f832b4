"""Discrete PID in parallel and ideal form, with derivative filter, output limits and anti-windup.

Parallel form (python-control / MATLAB ``pid``)::

    u_k = u0 + Kp e_k + Ki I_k + Kd D_k

Ideal form (seed 001, eq. 4: ``y = Kp [e + K_I ∫e + K_D de/dt]``)::

    u_k = u0 + Kp (e_k + Ki I_k + Kd D_k)

with ``e = r - y``, the forward-Euler integral ``I_{k+1} = I_k + Ts e_k`` (``I_0 = 0``) and the filtered
backward-difference derivative ``D_k = (Tf D_{k-1} + e_k - e_{k-1}) / (Tf + Ts)`` (``e_{-1} = e_0``: no kick at
start; ``Tf = 0`` gives the plain difference quotient). The output is limited to ``[u_min, u_max]``.

Anti-windup:
- ``"clamping"`` (conditional integration): the integral holds while the output is limited and the error
  would drive it further into the limit;
- ``"backcalc"``: ``I_{k+1} = I_k + Ts (e_k + (u_k - v_k) / (Tt · gain))`` with ``v`` the unlimited output;
- ``"none"``.

:func:`pid_law` is the pure update, shared with gain-scheduled controllers (the fuzzy-PID sets Kp each tick).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core.controller import AbstractController, read
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.variable import Variable
from .units import per_second, ratio, times_second

__all__ = ["PID", "pid_law", "pid_parameters", "FORMS", "ANTIWINDUP"]

FORMS = ("parallel", "ideal")
ANTIWINDUP = ("clamping", "backcalc", "none")


def pid_parameters(output_unit: str = "-", measurement_unit: str = "-", form: str = "parallel"):
    """The numbers a :class:`PID` reads, with their units: ``kp, ki, kd, tf, u_min, u_max``.

    Gains in the output unit per measurement unit (parallel form; the ideal form's ``ki`` is 1/s and ``kd``
    is s), ``tf`` in s, the limits in the output unit. ``u0`` and ``tt`` are construction constants (the
    operating point and the back-calculation time), not parameters of a set.
    """
    u, y = output_unit, measurement_unit
    ideal = form == "ideal"
    return (Param("kp", ratio(u, y)), Param("ki", "1/s" if ideal else per_second(u, y)),
            Param("kd", "s" if ideal else times_second(u, y)), Param("tf", "s"), Param("u_min", ratio(u, "-")),
            Param("u_max", ratio(u, "-")))


def pid_law(e, state, p, Ts, form="parallel", antiwindup="clamping"):
    """One PID update. ``state = (I, e_prev, D, started)``; ``p`` has kp, ki, kd, tf, u0, u_min, u_max, tt.

    Returns ``(u, v, new_state)`` with ``u`` the limited and ``v`` the unlimited output.
    """
    I, e_prev, D, started = state
    e_prev = jnp.where(started, e_prev, e)
    D = (p["tf"] * D + (e - e_prev)) / (p["tf"] + Ts)
    if form == "parallel":
        v = p["u0"] + p["kp"] * e + p["ki"] * I + p["kd"] * D
        igain = p["ki"]
    else:
        v = p["u0"] + p["kp"] * (e + p["ki"] * I + p["kd"] * D)
        igain = p["kp"] * p["ki"]
    u = jnp.clip(v, p["u_min"], p["u_max"])
    if antiwindup == "clamping":
        winding = ((v > p["u_max"]) & (e * igain > 0)) | ((v < p["u_min"]) & (e * igain < 0))
        I_next = jnp.where(winding, I, I + Ts * e)
    elif antiwindup == "backcalc":
        safe = jnp.where(igain == 0, 1.0, igain)
        I_next = I + Ts * (e + jnp.where(igain == 0, 0.0, (u - v) / (p["tt"] * safe)))
    else:
        I_next = I + Ts * e
    return u, v, (I_next, e, D, jnp.ones((), dtype=bool))


class PID(AbstractController):
    """A sampled single-loop PID.

    Parameters
    ----------
    measurement : str
        Name of the measured plant state or output (or of an upstream controller's output, e.g. a filter).
    reference : str
        Name of the set-point signal (a scenario signal or an upstream controller's output).
    output : str or Variable
        Name (and unit) of the written signal, normally a plant input.
    sample_time : float
        Ts [s].
    kp, ki, kd : float
        Gains (meaning by ``form``).
    tf : float
        Derivative filter time constant [s], >= 0.
    u0 : float
        Output bias (the operating-point input, for bumpless start).
    u_min, u_max : float
        Output limits.
    form : {"parallel", "ideal"}
    antiwindup : {"clamping", "backcalc", "none"}
    tt : float
        Tracking time constant of ``"backcalc"`` [s].
    measurement_unit : str
        Unit of the measurement, for the units of the declared gains (:attr:`parameters`,
        :func:`pid_parameters`); the output's unit is the output Variable's.
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    measurement: str = eqx.field(static=True)
    reference: str = eqx.field(static=True)
    form: str = eqx.field(static=True)
    antiwindup: str = eqx.field(static=True)
    parameters: tuple = eqx.field(static=True)

    def __init__(self, measurement, reference, output, sample_time, *, kp=1.0, ki=0.0, kd=0.0, tf=0.0,
                 u0=0.0, u_min=-jnp.inf, u_max=jnp.inf, form="parallel", antiwindup="clamping", tt=1.0,
                 measurement_unit="-"):
        if form not in FORMS:
            raise ParameterError("form", form, "one of " + ", ".join(FORMS))
        if antiwindup not in ANTIWINDUP:
            raise ParameterError("antiwindup", antiwindup, "one of " + ", ".join(ANTIWINDUP))
        if not sample_time > 0:
            raise ParameterError("sample_time", sample_time, "(0, inf) s")
        if not tf >= 0:
            raise ParameterError("tf", tf, "[0, inf) s")
        if not u_min < u_max:
            raise ParameterError("u_min", u_min, f"below u_max = {u_max}")
        # device_put, not jnp.asarray: the latter compiles a program per new shape (~25 ms each at start-up)
        self.params = {k: jax.device_put(np.float64(v)) for k, v in dict(
            kp=kp, ki=ki, kd=kd, tf=tf, u0=u0, u_min=u_min, u_max=u_max, tt=tt).items()}
        self.sample_time = float(sample_time)
        self.outputs = (output if isinstance(output, Variable) else Variable(output),)
        self.measurement, self.reference = measurement, reference
        self.form, self.antiwindup = form, antiwindup
        self.parameters = pid_parameters(self.outputs[0].unit, measurement_unit, form)

    def tracks(self) -> dict:
        return {self.reference: self.measurement}

    def init(self, p):
        z = jnp.zeros(())
        return (z, z, z, jnp.zeros((), dtype=bool))

    def initial_output(self, p):
        return {self.outputs[0].name: jnp.clip(p["u0"], p["u_min"], p["u_max"])}

    def step(self, t, y, r, state, p):
        e = read(y, r, self.reference) - read(y, r, self.measurement)
        u, _, state = pid_law(e, state, p, self.sample_time, self.form, self.antiwindup)
        return {self.outputs[0].name: u}, state

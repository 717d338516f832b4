"""Decentralised MIMO PI: independent sampled SISO loops, each pairing one measurement with one input.

The control law of García et al. (2012) as the reformer spec §15 defines it, for any pairing: loop ``i`` reads
measurement ``y_i`` and reference ``r_i`` and writes input ``u_i`` (sampled, zero-order hold, parallel form,
absolute units)::

    e_k = r_k − y_k,      u_k = sat(u_nom + K_p e_k + I_k),      I_{k+1} = I_k + K_i T_s e_k,   I_0 = 0

Bumpless start at the operating point (``u = u_nom`` before the first tick and at it while ``e = 0``).
Actuator limits ``[u_min, u_max]`` per loop; anti-windup by conditional integration: the integrator holds
while the output is limited and the error pushes further into the limit. The update is
:func:`h2loop.controllers.pid.pid_law` (parallel form, clamping), vectorised over the loops.
"""

from __future__ import annotations

import dataclasses
import math

import equinox as eqx
import jax
import jax.numpy as jnp

from ..core.controller import AbstractController
from ..core.errors import ParameterError
from ..core.variable import Variable
from .pid import pid_law

__all__ = ["Loop", "DecentralizedPI"]


@dataclasses.dataclass(frozen=True)
class Loop:
    """One SISO loop of a decentralised controller.

    Parameters
    ----------
    measurement : str
        Name of the measured plant state or output (e.g. ``"F_H2"``).
    reference : str
        Name of the set-point signal.
    output : str or Variable
        The written input (e.g. ``Variable("F_E", "mol/s")``).
    kp : float
        Proportional gain [output unit / measurement unit].
    ki : float
        Integral gain [output unit / (measurement unit · s)].
    u_nom : float
        The operating-point input (bias, bumpless start).
    u_min, u_max : float
        Actuator limits, ``u_min <= u_nom <= u_max``.
    """

    measurement: str
    reference: str
    output: str | Variable
    kp: float
    ki: float
    u_nom: float
    u_min: float = -math.inf
    u_max: float = math.inf

    def __post_init__(self):
        for name in ("kp", "ki", "u_nom"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"loop {self.measurement}: {name}", v, "a finite number")
        if not self.u_min < self.u_max:
            raise ParameterError(
                f"loop {self.measurement}: u_min", self.u_min, f"below u_max = {self.u_max:g}"
            )
        if not self.u_min <= self.u_nom <= self.u_max:
            raise ParameterError(
                f"loop {self.measurement}: u_nom",
                self.u_nom,
                f"[{self.u_min:g}, {self.u_max:g}] (the actuator limits)",
            )


class DecentralizedPI(AbstractController):
    """Several sampled PI loops ticking together (a diagonal MIMO controller).

    Parameters
    ----------
    loops : sequence of Loop
        The pairings, at least one; outputs must be distinct.
    sample_time : float
        T_s [s] of all loops.

    Notes
    -----
    ``params`` holds arrays of one entry per loop: ``kp, ki, u0, u_min, u_max`` (and ``kd = tf = 0``,
    ``tt = 1`` for the shared PID update), so gains can be batched and differentiated.
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    measurements: tuple = eqx.field(static=True)
    references: tuple = eqx.field(static=True)

    def __init__(self, loops, sample_time):
        loops = tuple(loops)
        if not loops or not all(isinstance(lp, Loop) for lp in loops):
            raise ParameterError("loops", loops, "a non-empty sequence of Loop")
        if not (isinstance(sample_time, int | float) and sample_time > 0 and math.isfinite(sample_time)):
            raise ParameterError("sample_time", sample_time, "(0, inf) s")
        outs = tuple(lp.output if isinstance(lp.output, Variable) else Variable(lp.output) for lp in loops)
        if len({v.name for v in outs}) != len(outs):
            raise ParameterError("loops", [v.name for v in outs], "loops writing distinct inputs")
        n = len(loops)
        arr = lambda key: jnp.asarray([float(getattr(lp, key)) for lp in loops])  # noqa: E731
        self.params = {
            "kp": arr("kp"),
            "ki": arr("ki"),
            "u0": arr("u_nom"),
            "u_min": arr("u_min"),
            "u_max": arr("u_max"),
            "kd": jnp.zeros(n),
            "tf": jnp.zeros(n),
            "tt": jnp.ones(n),
        }
        self.sample_time = float(sample_time)
        self.outputs = outs
        self.measurements = tuple(lp.measurement for lp in loops)
        self.references = tuple(lp.reference for lp in loops)

    def init(self, p):
        n = len(self.outputs)
        z = jnp.zeros(n)
        return (z, z, z, jnp.zeros(n, dtype=bool))

    def initial_output(self, p):
        u = jnp.clip(p["u0"], p["u_min"], p["u_max"])
        return {v.name: u[i] for i, v in enumerate(self.outputs)}

    def step(self, t, y, r, state, p):
        e = jnp.stack([r[ref] - y[m] for ref, m in zip(self.references, self.measurements, strict=True)])
        law = lambda e_, s_, p_: pid_law(e_, s_, p_, self.sample_time, "parallel", "clamping")  # noqa: E731
        u, _, state = jax.vmap(law)(e, state, p)
        return {v.name: u[i] for i, v in enumerate(self.outputs)}, state

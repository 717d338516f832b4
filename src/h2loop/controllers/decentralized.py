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
from ..core.declare import Param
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
    ``params`` holds one dict per loop, ``params["loop1"]``, ``params["loop2"]``, ...: ``kp, ki, u0, u_min,
    u_max``, so gains can be batched and differentiated. The controller declares (:attr:`parameters`) the
    gains it reads as ``kp1, ki1, kp2, ki2, ...`` in absolute SI units (output unit per measurement unit, per
    second for ``ki``): a system binds them from ``controller.kp1`` etc. by :class:`h2loop.core.declare.Binding`.
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    measurements: tuple = eqx.field(static=True)
    references: tuple = eqx.field(static=True)
    parameters: tuple = eqx.field(static=True)

    def __init__(self, loops, sample_time):
        loops = tuple(loops)
        if not loops or not all(isinstance(lp, Loop) for lp in loops):
            raise ParameterError("loops", loops, "a non-empty sequence of Loop")
        if not (isinstance(sample_time, int | float) and sample_time > 0 and math.isfinite(sample_time)):
            raise ParameterError("sample_time", sample_time, "(0, inf) s")
        outs = tuple(lp.output if isinstance(lp.output, Variable) else Variable(lp.output) for lp in loops)
        if len({v.name for v in outs}) != len(outs):
            raise ParameterError("loops", [v.name for v in outs], "loops writing distinct inputs")
        keys = ("kp", "ki", "u_nom", "u_min", "u_max")
        self.params = {f"loop{i + 1}": {("u0" if k == "u_nom" else k): jnp.asarray(float(getattr(lp, k)))
                                        for k in keys} for i, lp in enumerate(loops)}
        self.parameters = tuple(q for i in range(1, len(loops) + 1) for q in (
            Param(f"kp{i}", "SI", path=(f"loop{i}", "kp")), Param(f"ki{i}", "SI/s", path=(f"loop{i}", "ki"))))
        self.sample_time = float(sample_time)
        self.outputs = outs
        self.measurements = tuple(lp.measurement for lp in loops)
        self.references = tuple(lp.reference for lp in loops)

    def loop_arrays(self, p):
        """The loops' numbers as arrays over the loops (in loop order; never dict order), as ``pid_law`` reads."""
        names = [f"loop{i + 1}" for i in range(len(self.outputs))]
        out = {k: jnp.stack([p[n][k] for n in names]) for k in ("kp", "ki", "u0", "u_min", "u_max")}
        zero = jnp.zeros(len(names))
        return out | {"kd": zero, "tf": zero, "tt": zero + 1.0}

    def tracks(self) -> dict:
        return dict(zip(self.references, self.measurements, strict=True))

    def init(self, p):
        n = len(self.outputs)
        z = jnp.zeros(n)
        return (z, z, z, jnp.zeros(n, dtype=bool))

    def initial_output(self, p):
        p = self.loop_arrays(p)
        u = jnp.clip(p["u0"], p["u_min"], p["u_max"])
        return {v.name: u[i] for i, v in enumerate(self.outputs)}

    def step(self, t, y, r, state, p):
        e = jnp.stack([r[ref] - y[m] for ref, m in zip(self.references, self.measurements, strict=True)])
        law = lambda e_, s_, p_: pid_law(e_, s_, p_, self.sample_time, "parallel", "clamping")  # noqa: E731
        u, _, state = jax.vmap(law)(e, state, self.loop_arrays(p))
        return {v.name: u[i] for i, v in enumerate(self.outputs)}, state

"""Discrete controllers: ``init(p) -> state`` and ``step(t, y, r, state, p) -> (u, state)``.

A controller ticks at its ``sample_time``; the engine holds its outputs between ticks (zero-order hold). ``y``
is a dict of the plant's measurements (every state and output by name, evaluated with the inputs still held
from the previous tick); ``r`` is a dict of the scenario's signals and of the outputs of the controllers listed
before this one, so loops can be cascaded. ``u`` is a dict keyed by the names in ``outputs``. Because state is
passed in and out, the engine can ``lax.scan`` over ticks and ``vmap`` over designs.
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax.numpy as jnp

from .variable import Variable

__all__ = ["AbstractController", "read"]


class AbstractController(eqx.Module):
    """Abstract base of every controller.

    Subclasses are final and define ``params`` (a pytree of arrays), ``sample_time`` (seconds, static),
    ``outputs`` (the named signals they write) and :meth:`init` and :meth:`step`.
    """

    params: eqx.AbstractVar[object]
    sample_time: eqx.AbstractVar[float]
    outputs: eqx.AbstractVar[tuple[Variable, ...]]

    @abc.abstractmethod
    def init(self, p):
        """Initial controller state (a pytree of arrays)."""

    @abc.abstractmethod
    def step(self, t, y, r, state, p):
        """One tick: return ``(u, new_state)`` with ``u`` a dict keyed by output names."""

    def initial_output(self, p) -> dict:
        """The outputs held before the first tick (what the plant sees at t = 0⁻). Default: zeros."""
        return {v.name: jnp.zeros(()) for v in self.outputs}

    def tracks(self) -> dict:
        """``{reference signal: measurement}``: the signals this controller compares with a measurement, so a
        reference takes the measurement's unit (:mod:`h2loop.core.signal_units`). Default: none."""
        return {}


def read(y: dict, r: dict, name: str):
    """The signal ``name`` from the measurements ``y``, else from the bus ``r`` (signals, upstream outputs).

    Lets a loop measure a filtered or estimated value produced by an upstream controller.
    """
    if name in y:
        return y[name]
    if name in r:
        return r[name]
    from .errors import UnknownNameError

    raise UnknownNameError("signal (neither a plant state/output nor a signal or controller output)", name,
                           list(y) + list(r))

"""The continuous-time plant: ``dx/dt = f(t, x, u, p)``, ``y = g(t, x, u, p)``.

A plant is an immutable equinox module. Its structure (which states, inputs and outputs exist) is static; its
numbers live in ``params``, a pytree of arrays, so the same plant is jit-compiled once, vmapped over many
parameter sets and differentiated for linearisation. States, inputs and outputs are named and carry units.
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax.numpy as jnp

from .variable import Variable

__all__ = ["AbstractPlant"]


class AbstractPlant(eqx.Module):
    """Abstract base of every plant.

    Subclasses are final and define ``params`` (a pytree of arrays, the parameter set as numbers), the
    tuples ``states``, ``inputs`` and ``outputs`` of :class:`~h2loop.core.Variable` (static fields, e.g.
    ``states: tuple = eqx.field(static=True, default=variables(("speed", "m/s")))``), and the methods
    :meth:`f` and :meth:`g`.
    """

    params: eqx.AbstractVar[object]

    states: eqx.AbstractVar[tuple[Variable, ...]]
    inputs: eqx.AbstractVar[tuple[Variable, ...]]
    outputs: eqx.AbstractVar[tuple[Variable, ...]]

    @abc.abstractmethod
    def f(self, t, x, u, p):
        """Time derivative of the state vector ``x`` (shape ``(n_states,)``) under inputs ``u``."""

    def g(self, t, x, u, p):
        """Output vector (shape ``(n_outputs,)``). Default: no outputs beyond the states."""
        return jnp.zeros((0,), dtype=x.dtype)

    elementwise_inputs = False
    """Whether ``f`` and ``g`` read ``u`` only element by element (``u[i]``): a composite then passes the
    inputs as a tuple, which keeps a held input a loop invariant (faster loops); otherwise as one vector."""

    def initial_state(self, p):
        """The state the scenario starts from unless it names another. Default: zeros."""
        return jnp.zeros((len(self.states),))

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        """:meth:`g` in array namespace ``xp``: ``numpy`` evaluates logged samples (arrays of samples in every
        ``x[i]``, ``u[i]``) without compiling. Default: :meth:`g` (JAX). A component whose equations are
        written for any namespace overrides this and lets :meth:`g` call it with ``jax.numpy``."""
        return self.g(t, x, u, p)

    def feedthrough(self) -> dict | None:
        """Which inputs each output reads: ``{output name: (input names)}``; ``None`` (default) means every
        output may read every input. :func:`~h2loop.core.connect` uses it to order the evaluation of outputs
        and to tell a real algebraic loop from a false one; an output missing from the mapping reads no
        input."""
        return None

    def constrain(self, x, p):
        """Projection applied after every fixed step (e.g. a diode keeping a current >= 0). Default: none."""
        return x

    # -- names ------------------------------------------------------------------------------------------
    def state_index(self, name: str) -> int:
        """Index of the state called ``name`` (name or label)."""
        return _index(self.states, name, "state")

    def input_index(self, name: str) -> int:
        """Index of the input called ``name`` (name or label)."""
        return _index(self.inputs, name, "input")

    def output_index(self, name: str) -> int:
        """Index of the output called ``name`` (name or label)."""
        return _index(self.outputs, name, "output")


def _index(vs, name, kind):
    from .errors import UnknownNameError

    for i, v in enumerate(vs):
        if name in (v.name, v.label):
            return i
    raise UnknownNameError(kind, name, [v.name for v in vs])

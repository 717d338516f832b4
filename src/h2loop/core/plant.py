"""The continuous-time plant: ``dx/dt = f(t, x, u, p)``, ``y = g(t, x, u, p)``.

A plant is an immutable equinox module. Its structure (which states, inputs and outputs exist) is static; its
numbers live in ``params``, a pytree of arrays, so the same plant is jit-compiled once, vmapped over many
parameter sets and differentiated for linearisation. States, inputs and outputs are named and carry units.
"""

from __future__ import annotations

import abc
from typing import ClassVar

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

    costly_initial_state: ClassVar[bool] = False
    """True for a plant whose :meth:`initial_state` solves for something (a steady state by iteration). A
    single run (:func:`h2loop.simulate`) then evaluates it before the loop, with its own compiled program shared
    by every loop of the plant, instead of compiling it into each loop; a batch keeps it inside (per design)."""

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

    # -- optional capabilities (a solver reads them; a plant overrides the ones it has) ------------------
    own_ticks: ClassVar[bool] = False
    """True for a plant that advances itself over a controller tick by its own scheme (:meth:`tick_advance`),
    run by the solver ``"cosim"`` (:class:`h2loop.sim.solvers.PlantTicks`) and by no other."""

    def tick_advance(self, signals, batched=False):
        """``advance(t0, dt, x, u, p) -> (x1, status)`` over one tick, for a plant with :attr:`own_ticks`
        (``signals``: the scenario's, for schedules sampled inside the tick; ``batched``: the form traced for a
        batch of designs). The default plant has none: its solver advances it."""
        raise NotImplementedError(f"{type(self).__name__} has no tick scheme of its own (own_ticks is False)")

    def block_structure(self):
        """The block pattern of ``∂f/∂x``, or ``None`` (the default) when the plant declares none.

        A plant that overrides this returns ``(sizes, far)``: its state splits into consecutive blocks of the
        given sizes (summing to the number of states), and block ``b`` depends only on itself, on block
        ``b − 1`` and on block ``far[b]`` (an earlier block ``< b − 1``, or −1 for none). A tubular reactor
        discretised by the method of lines is such a chain of node blocks. The stiff solver
        :class:`h2loop.sim.solvers.ROS3` then assembles the Jacobian from a few Jacobian-vector products and
        solves its linear systems by block forward substitution; ``None`` makes it one dense block.
        """
        return None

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

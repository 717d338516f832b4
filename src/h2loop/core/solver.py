"""The solver interface: how a plant is advanced over one interval with its inputs held.

A solver is an immutable equinox module (its settings: step, tolerances, step limit) with an ``init``/``advance``
pair, as a controller is ``init``/``step``: the state it carries from one interval to the next (a step size, a
Jacobian, the last step for interpolation) lives in a pytree that the caller threads through, so the same solver
object runs under ``lax.scan`` over ticks and ``jax.vmap`` over designs. The concrete solvers live in
:mod:`h2loop.sim.solvers` (``RK4``, ``Tsit5``, ``Dopri5``, ``Kvaerno5``, ``ROS3``, ``ROS34PW2``);
:class:`SolverStatus` is the outcome of one interval.
"""

from __future__ import annotations

import abc
import enum

import equinox as eqx

__all__ = ["AbstractSolver", "SolverStatus"]


class SolverStatus(enum.IntEnum):
    """Outcome of a run or of one interval (an ``int32`` under jit; the worst of several wins).

    Each member's :attr:`message` says what went wrong and what to try.
    """

    OK = 0
    STEP_LIMIT = 1
    NONFINITE = 2

    @property
    def message(self) -> str:
        """What the status means and what to do about it."""
        return _MESSAGES[self]


_MESSAGES = {
    SolverStatus.OK: "ok",
    SolverStatus.STEP_LIMIT: "the solver failed (step limit or no convergence): try a smaller step, looser "
                             "tolerances or a larger simulation.max_steps",
    SolverStatus.NONFINITE: "the state became NaN or infinite: check the parameters and initial state",
}


class AbstractSolver(eqx.Module):
    """Abstract base of every solver: advance ``dx/dt = plant.f(t, x, u, p)`` over ``[t0, t0 + dt]``, ``u`` held.

    The interface is usable on any :class:`~h2loop.core.AbstractPlant`, outside the engine as well as inside
    it (a composite plant may hold one solver per component and advance each between communication ticks)::

        state = solver.init(plant, t0, x0, u, p)            # once, before the first interval
        x1, state, status = solver.advance(plant, t0, dt, x0, u, p, state)
        x2, state, status = solver.advance(plant, t0 + dt, dt, x1, u_new, p, state)
        ...

    Contract
    --------
    - ``t0`` is a float scalar (a tracer under jit), ``dt > 0`` the interval length (a Python float: a fixed-step
      solver derives its number of steps from it), ``x`` the state (shape ``(n_states,)``), ``u`` the inputs held
      on the whole interval (shape ``(n_inputs,)``), ``p`` the plant's parameter pytree. ``advance`` returns the
      state at ``t0 + dt`` after :meth:`~h2loop.core.AbstractPlant.constrain`, the new solver state and a
      :class:`SolverStatus` code (``int32``).
    - The solver state is a cache: the result never depends on it beyond the solver's tolerance. What depends
      on the exact state and inputs (a step already taken past ``t0``, the Jacobian at the current point of a
      Rosenbrock method) a solver reuses only when the call continues the previous one, i.e. the same ``t0`` as
      the previous call's end, the same ``x`` as it returned and the same ``u``; otherwise it restarts from
      ``(t0, x)``. What only steers its cost (a step size; for a W-method, whose order holds with any matrix in
      place of the Jacobian, an older Jacobian) it may keep across any call. So a caller may change ``x`` or
      ``u`` between calls (an event, a coupling update) without telling the solver.
    - ``init`` and ``advance`` are pure and traceable: no Python control flow on traced values, no side effects;
      the state has the same structure and shapes after every call (``lax.scan`` carries it). A failure is
      reported through the status, never raised, so one failing design of a batch leaves the others running.
    - Settings are static: fields are Python numbers, so a solver is hashable and compiles once per settings.

    Subclasses are final and define :attr:`name` (the label shown in results), :meth:`init` and :meth:`advance`.
    A plant's optional capabilities (e.g. :meth:`~h2loop.core.AbstractPlant.block_structure`) are read from the
    base-class declaration, never from attributes probed by name.
    """

    name: eqx.AbstractClassVar[str]

    @abc.abstractmethod
    def init(self, plant, t0, x0, u, p):
        """The solver state before the first interval starting at ``(t0, x0)`` with inputs ``u``."""

    @abc.abstractmethod
    def advance(self, plant, t0, dt: float, x, u, p, state):
        """``(x1, state, status)``: the plant advanced from ``(t0, x)`` to ``t0 + dt`` with ``u`` held."""

    def check(self, plant) -> None:
        """Raise a clear :class:`~h2loop.core.H2loopError` when this solver cannot advance ``plant`` (called
        before tracing, so the error names the plant and the setting); by default every plant is accepted."""

    def batched(self) -> AbstractSolver:
        """The form traced for a batch of designs (``jax.vmap``); by default the solver itself."""
        return self

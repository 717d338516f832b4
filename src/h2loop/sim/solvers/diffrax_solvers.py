"""``Tsit5``, ``Dopri5`` (explicit) and ``Kvaerno5`` (implicit, stiff): diffrax's adaptive solvers per interval.

Each interval is its own initial-value problem on ``[t0, t0 + dt]`` with the inputs held, so no step straddles
a discontinuity. The solver state carries the first trial step of the next interval: the mean accepted step
of the last one. A failure (step limit, non-convergence) is a status code, never raised.

``adjoint`` picks how JAX differentiates each interval's solve (diffrax's adjoints): ``"recursive"``
(``RecursiveCheckpointAdjoint``, the default: reverse mode through the solver's own steps, checkpointed),
``"backsolve"`` (``BacksolveAdjoint``: the continuous adjoint equations solved backwards, gradients accurate to
the tolerances), ``"forward"`` (``ForwardMode``: forward mode, ``jax.jvp``; the others allow only reverse mode).
"""

from __future__ import annotations

import abc
from typing import ClassVar

import diffrax
import jax.numpy as jnp

from ...core.errors import ParameterError
from ...core.solver import AbstractSolver, SolverStatus

__all__ = ["Tsit5", "Dopri5", "Kvaerno5", "ADJOINTS"]

ADJOINTS = {"recursive": diffrax.RecursiveCheckpointAdjoint, "backsolve": diffrax.BacksolveAdjoint,
            "forward": diffrax.ForwardMode}
"""``adjoint`` name → diffrax's adjoint class."""


class _AbstractDiffrax(AbstractSolver):
    """Common body of the diffrax solvers (abstract: the concrete classes name their diffrax solver)."""

    rtol: float = 1e-8
    atol: float = 1e-10
    max_steps: int = 4096
    adjoint: str = "recursive"

    def __check_init__(self):
        if self.adjoint not in ADJOINTS:
            raise ParameterError("adjoint", self.adjoint, "one of " + ", ".join(ADJOINTS))

    @abc.abstractmethod
    def _solver(self):
        """The diffrax solver object."""

    def init(self, plant, t0, x0, u, p):
        return jnp.asarray(jnp.inf)

    def advance(self, plant, t0, dt, x, u, p, state):
        term = diffrax.ODETerm(lambda t, x, args: plant.f(t, x, args[0], args[1]))
        sol = diffrax.diffeqsolve(
            term, self._solver(), t0=t0, t1=t0 + dt, dt0=jnp.minimum(state, dt), y0=x, args=(u, p),
            saveat=diffrax.SaveAt(t1=True), stepsize_controller=diffrax.PIDController(rtol=self.rtol, atol=self.atol),
            max_steps=self.max_steps, throw=False, adjoint=ADJOINTS[self.adjoint](),
        )
        x1 = plant.constrain(sol.ys[-1], p)
        ok = sol.result == diffrax.RESULTS.successful
        status = jnp.where(ok, SolverStatus.OK, SolverStatus.STEP_LIMIT).astype(jnp.int32)
        h = dt / jnp.maximum(sol.stats["num_accepted_steps"], 1)
        return x1, jnp.where(ok, h, state), status


class Tsit5(_AbstractDiffrax):
    """Tsitouras' 5(4) explicit Runge-Kutta (diffrax), adaptive; for non-stiff plants.

    Parameters: ``rtol``, ``atol`` (local error tolerances), ``max_steps`` (per interval), ``adjoint`` (how it
    is differentiated, see the module doc).
    """

    name: ClassVar[str] = "tsit5"

    def _solver(self):
        return diffrax.Tsit5()


class Dopri5(_AbstractDiffrax):
    """Dormand-Prince 5(4) explicit Runge-Kutta (diffrax), adaptive; for non-stiff plants.

    Parameters: ``rtol``, ``atol`` (local error tolerances), ``max_steps`` (per interval), ``adjoint`` (how it
    is differentiated, see the module doc).
    """

    name: ClassVar[str] = "dopri5"

    def _solver(self):
        return diffrax.Dopri5()


class Kvaerno5(_AbstractDiffrax):
    """Kværnø's 5(4) ESDIRK (diffrax), adaptive and implicit; for stiff plants.

    Parameters: ``rtol``, ``atol`` (local error tolerances), ``max_steps`` (per interval), ``adjoint`` (how it
    is differentiated, see the module doc).
    """

    name: ClassVar[str] = "kvaerno5"

    def _solver(self):
        return diffrax.Kvaerno5()

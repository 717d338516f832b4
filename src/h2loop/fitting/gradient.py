"""How a fit differentiates its residuals: forward or reverse mode, checkpointed ticks, diffrax's adjoint.

The fit file's ``[options]`` choose (:class:`Gradient`):

- ``gradient = "forward"`` (the default but on diffrax's solvers: the faster for the few parameters of a fit,
  ``benchmarks/bench_fit.py``) runs the simulation once with the primal and every tangent direction and keeps
  the dense ``m x n`` Jacobian (:func:`dense_jvp`); the plan logs only the columns the residuals read, and its
  small buffers are sized for the tangents (:attr:`h2loop.sim.plan.Plan.lanes`). ``gradient = "reverse"``
  takes one backward pass per residual (``jax.vjp``, vmapped): the default on diffrax's adaptive solvers.
- ``checkpoint = true`` (reverse mode only; the default there) wraps each tick in ``jax.checkpoint``
  (:attr:`h2loop.sim.plan.Plan.checkpoint`): the backward pass recomputes a tick's RK4 stages instead of
  storing every stage of every tick (half the time of plain reverse mode on the 120 s bicycle).
- ``adjoint = "recursive" | "backsolve"`` (reverse mode on diffrax's adaptive solvers only): diffrax's
  ``RecursiveCheckpointAdjoint`` (the default; the exact derivative of the discrete solve) or
  ``BacksolveAdjoint`` (the continuous adjoint, accurate to the solver's tolerances). Forward mode on those
  solvers uses diffrax's ``ForwardMode``.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from ..core.errors import ParameterError

__all__ = ["Gradient", "GRADIENTS", "ADJOINTS", "JACOBIAN_LIMIT", "NONFINITE_RESIDUAL", "dense_jvp", "configure"]

GRADIENTS = ("forward", "reverse")
"""Values of ``[options] gradient``."""
ADJOINTS = ("recursive", "backsolve")
"""Values of ``[options] adjoint`` (diffrax's adjoints for reverse mode)."""

NONFINITE_RESIDUAL = 1e8
"""Residual given where the simulation is not finite (a failed design): the optimiser rejects such a step."""

JACOBIAN_LIMIT = 1e8
"""Largest entry of the Jacobian of the residuals in the internal variables the fit accepts: beyond it a change
of 1e-8 in one internal variable (about 1e-8 relative in its parameter) would move a residual by one unit."""


@dataclasses.dataclass(frozen=True)
class Gradient:
    """The differentiation options of a fit (None: the default)."""

    method: str | None = None
    checkpoint: bool | None = None
    adjoint: str | None = None

    def __post_init__(self):
        for key, value, valid in (("gradient", self.method, GRADIENTS), ("adjoint", self.adjoint, ADJOINTS)):
            if value is not None and value not in valid:
                raise ParameterError(f"options.{key}", value, "one of " + ", ".join(f'"{v}"' for v in valid))
        if self.method == "forward" and self.checkpoint is not None:
            raise ParameterError("options.checkpoint", self.checkpoint, 'only with gradient = "reverse"')
        if self.method == "forward" and self.adjoint is not None:
            raise ParameterError("options.adjoint", self.adjoint, 'only with gradient = "reverse"')

    def resolved(self, plans) -> Gradient:
        """The options with the method decided: as given; else reverse mode where a checkpoint or an adjoint is
        asked for or a scenario runs on a diffrax solver, forward mode otherwise."""
        if self.method is not None:
            return self
        reverse = self.checkpoint is not None or self.adjoint is not None or any(_is_diffrax(p.solver)
                                                                                 for p in plans)
        return dataclasses.replace(self, method="reverse" if reverse else "forward")


def _is_diffrax(solver) -> bool:
    return "diffrax" in type(solver).__module__


def configure(plan, gradient: Gradient, designs: int, directions: int):
    """``plan`` set up for the fit's derivative (``gradient`` resolved): lanes for forward mode, checkpointed
    ticks or diffrax's adjoint for reverse mode. Refuses an adjoint on a solver that has none."""
    adaptive = _is_diffrax(plan.solver)
    if gradient.adjoint is not None and not adaptive:
        raise ParameterError("options.adjoint", gradient.adjoint, "only with an adaptive diffrax solver (simulation"
                             f'.solver = "tsit5", "dopri5" or "kvaerno5"; this scenario runs {plan.method})')
    if gradient.method == "forward":
        solver = dataclasses.replace(plan.solver, adjoint="forward") if adaptive else plan.solver
        return dataclasses.replace(plan, solver=solver, lanes=designs * max(directions, 1))
    solver = dataclasses.replace(plan.solver, adjoint=gradient.adjoint or "recursive") if adaptive else plan.solver
    return dataclasses.replace(plan, solver=solver, lanes=designs, checkpoint=gradient.checkpoint is not False)


def dense_jvp(fn, mode: str = "fwd"):
    """``fn`` whose derivative is one pass for the whole Jacobian, kept as a dense matrix.

    ``jax.linearize`` (what optimistix's ``jac="fwd"`` uses) of the plain simulation keeps every intermediate
    value of every RK4 stage of every tick for its tangent pass, as reverse mode does, and repeats that pass for
    each product with the Jacobian; here (``mode="fwd"``) the primal and all ``n`` tangent directions run
    together in one simulation (``jax.jacfwd``) and only the ``m x n`` Jacobian is kept. ``mode="rev"`` takes
    it in reverse mode (``jax.vjp``, one backward pass per residual, vmapped).

    The Jacobian is computed at ``stop_gradient(z)``, a point without tangent, and handed to the derivative
    rule: under the optimiser's ``jax.linearize`` (or ``jax.grad``) the simulation is then traced as it is. A
    computation inside a derivative rule is partially evaluated instead, which rewrites every loop and hoists
    each static slice of the packed invariants (:mod:`h2loop.sim.hoist`) out of it as a scalar of its own:
    hundreds of buffers read by every kernel of the RK4 loop (1.4x the time of the 120 s bicycle's gradient).

    Where the Jacobian is not finite or exceeds :data:`JACOBIAN_LIMIT`, the residuals are given as
    :data:`NONFINITE_RESIDUAL`: the optimiser rejects the step, as at a failed simulation. Such exploding
    sensitivities are those of a loop that chatters (a limiter switching tick by tick): the exact derivative
    of one path is then no guide to the cost.
    """

    def jacobian(z):
        if mode == "rev":
            r, vjp = jax.vjp(fn, z)
            (J,) = jax.vmap(vjp)(jnp.eye(r.shape[0], dtype=r.dtype))
        else:
            J, r = jax.jacfwd(lambda x: _twice(fn(x)), has_aux=True)(z)
        bad = ~jnp.all(jnp.isfinite(J)) | (jnp.max(jnp.abs(J), initial=0.0) > JACOBIAN_LIMIT)
        return jnp.where(bad, 0.0, J), jnp.where(bad, NONFINITE_RESIDUAL, r)

    def f(z):
        J, r = jacobian(jax.lax.stop_gradient(z))
        return _given(z, J, r)

    return f


@jax.custom_jvp
def _given(z, J, r):
    """``r``, with the derivative ``J`` in ``z``."""
    return r


@_given.defjvp
def _given_jvp(primals, tangents):
    _, J, r = primals
    return r, J @ tangents[0]


def _twice(r):
    return r, r

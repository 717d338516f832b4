"""Operating points (equilibria) of any plant: solve ``f(t, x, u, p) = 0`` by Newton's method.

The unknowns are the states ``x`` and, optionally, some inputs ``u_free``; the equations are
``f(t, x, u, p) = 0`` and, for every fixed output ``y_k = r_k`` (an output or a state of the plant),
``g_k(t, x, u, p) − r_k = 0`` — python-control's ``find_operating_point`` with ``iy``/``iu``. The Jacobian of
the residual comes from ``jax.jacfwd``; each Newton step ``Δz = −J⁺ F`` (``J⁺`` the inverse or, for as many
unknowns as equations not matching, the least-squares pseudo-inverse) is halved until ``‖F‖₂`` decreases
(simple backtracking, at most 30 halvings). Converged when ``max |F| ≤ atol``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import ParameterError, SimulationError, UnknownNameError
from ..core.plant import AbstractPlant
from ..core.variable import Variable

__all__ = ["OperatingPoint", "find_operating_point"]


@dataclasses.dataclass(frozen=True)
class OperatingPoint:
    """An equilibrium of a plant.

    Attributes
    ----------
    x, u, y : numpy.ndarray
        States, inputs and outputs ``g(t, x, u, p)`` at the operating point (SI units).
    states, inputs, outputs : tuple of Variable
        Their names and units (the plant's).
    residual : float
        ``max |F|`` of the final residual (state derivatives and fixed-output errors).
    iterations : int
        Newton iterations taken.
    converged : bool
        ``residual <= atol``.
    """

    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    states: tuple[Variable, ...]
    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    residual: float
    iterations: int
    converged: bool

    def as_dict(self) -> dict[str, float]:
        """Every state, input and output by label (``"name [unit]"``)."""
        out = {}
        for vs, vals in ((self.states, self.x), (self.inputs, self.u), (self.outputs, self.y)):
            out.update({v.label: float(a) for v, a in zip(vs, vals, strict=True)})
        return out


def _vector(v, n, name):
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(name, v, f"{n} numbers") from None
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ParameterError(name, a.tolist(), f"{n} finite numbers")
    return a


def _index(vs: Sequence[Variable], name: str, kind: str) -> int | None:
    for i, v in enumerate(vs):
        if name in (v.name, v.label):
            return i
    return None


def find_operating_point(plant: AbstractPlant, u0, x_guess=None, params=None, *, t: float = 0.0,
                         fix_outputs: Mapping[str, float] | None = None,
                         free_inputs: Sequence[str] | None = None, atol: float = 1e-10,
                         max_iter: int = 50, raise_on_failure: bool = True) -> OperatingPoint:
    """Equilibrium ``f(t, x, u, p) = 0`` of ``plant``, optionally with outputs fixed and some inputs free.

    Parameters
    ----------
    plant : AbstractPlant
        Any plant.
    u0 : array_like, shape (n_inputs,)
        Inputs (SI); the initial guess of those listed in ``free_inputs``.
    x_guess : array_like, shape (n_states,), optional
        Initial guess of the states; default ``plant.initial_state(params)``.
    params : pytree, optional
        Plant parameters; default ``plant.params``.
    t : float
        Time at which ``f`` is evaluated [s] (autonomous plants ignore it).
    fix_outputs : mapping of str to float, optional
        Target values of outputs or states (by name or label), e.g. ``{"F_H2": 6.39e-3}``.
    free_inputs : sequence of str, optional
        Inputs (by name or label) solved for; usually as many as ``fix_outputs``. With more unknowns than
        equations the minimum-norm Newton step is taken; with fewer, the least-squares one.
    atol : float
        Convergence tolerance on ``max |F|`` (state derivatives in their SI units per second).
    max_iter : int
        Newton iterations at most.
    raise_on_failure : bool
        Raise :class:`~h2loop.core.SimulationError` when not converged (default), else return the last
        iterate with ``converged=False``.

    Returns
    -------
    OperatingPoint

    See Also
    --------
    linearize : the linear model at the operating point found.

    Examples
    --------
    Two cascaded lags with unit gains: the input that holds ``z`` at 0.5 is 0.5, and so is ``x``:

    >>> import h2loop
    >>> from h2loop.analysis import find_operating_point
    >>> from h2loop.models import LinearPlant
    >>> a = LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")])
    >>> b = LinearPlant([[-2.0]], [[2.0]], states=[("z", "-")], inputs=[("w", "-")])
    >>> ab = h2loop.connect({"a": a, "b": b}, [("a.x", "b.w")])
    >>> op = find_operating_point(ab, [1.0], fix_outputs={"b.z": 0.5}, free_inputs=["a.u"])
    >>> op.converged, op.u.round(12).tolist(), op.x.round(12).tolist()
    (True, [0.5], [0.5, 0.5])
    """
    p = plant.params if params is None else params
    n, m = len(plant.states), len(plant.inputs)
    u0 = _vector(u0, m, "u0")
    x0 = _vector(plant.initial_state(p) if x_guess is None else x_guess, n, "x_guess")
    if not (np.isfinite(atol) and atol > 0):
        raise ParameterError("atol", atol, "a tolerance > 0")
    if int(max_iter) < 1:
        raise ParameterError("max_iter", max_iter, "an integer >= 1")
    free = _free_inputs(plant, free_inputs)
    fixes = _fixes(plant, fix_outputs)
    res_jac = jax.jit(_residual_and_jacobian(plant, t, p, u0, free, fixes))
    fixed_vs = [(plant.outputs if k == "output" else plant.states)[i] for k, i, _ in fixes]
    labels = [v.name for v in plant.states] + [f"fixed {v.name}" for v in fixed_vs]
    z = np.concatenate([x0, u0[free]])
    F, J = (np.asarray(a) for a in res_jac(z))
    if not np.all(np.isfinite(F)):
        bad = [labels[i] for i in np.flatnonzero(~np.isfinite(F))][:5]
        raise ParameterError("x_guess", x0.tolist(), "a state where f is finite",
                             hint=f"f is not finite at the guess for {bad}")
    z, F, J, it = _newton(res_jac, z, F, J, atol, max_iter)
    resid = float(np.max(np.abs(F)))
    converged = bool(resid <= atol)
    if not converged and raise_on_failure:
        raise _not_converged(F, J, it, labels, atol, max_iter)
    x = z[:n]
    u = u0.copy()
    u[free] = z[n:]
    y = np.asarray(jax.jit(lambda x, u: plant.g(t, x, u, p))(jnp.asarray(x), jnp.asarray(u)))
    return OperatingPoint(x=x, u=u, y=y, states=tuple(plant.states), inputs=tuple(plant.inputs),
                          outputs=tuple(plant.outputs), residual=resid, iterations=it, converged=converged)


def _free_inputs(plant, names) -> list[int]:
    """Indices of the inputs ``names`` (by name or label) solved for."""
    free = []
    for name in names or ():
        i = _index(plant.inputs, name, "input")
        if i is None:
            raise UnknownNameError("input", name, [v.name for v in plant.inputs])
        free.append(i)
    return free


def _fixes(plant, fix_outputs) -> list[tuple[str, int, float]]:
    """``(kind, index, value)`` of each fixed output or state (an output first where both have the name)."""
    fixes = []
    for name, value in (fix_outputs or {}).items():
        i = _index(plant.outputs, name, "output")
        kind = "output"
        if i is None:
            i, kind = _index(plant.states, name, "state"), "state"
        if i is None:
            raise UnknownNameError("output or state", name,
                                   [v.name for v in plant.outputs] + [v.name for v in plant.states])
        fixes.append((kind, i, float(_vector(value, 1, f"fix_outputs[{name!r}]")[0])))
    return fixes


def _residual_and_jacobian(plant, t, p, u0, free, fixes):
    """``z -> (F(z), dF/dz)`` for the unknowns ``z = [x, u[free]]``: ``f`` and the fixed outputs' errors."""
    n = len(plant.states)
    free_idx = jnp.asarray(free, dtype=int)
    out_idx = [i for k, i, _ in fixes if k == "output"]
    st_idx = [i for k, i, _ in fixes if k == "state"]
    out_val = jnp.asarray([v for k, _, v in fixes if k == "output"])
    st_val = jnp.asarray([v for k, _, v in fixes if k == "state"])

    def residual(z):
        x = z[:n]
        u = jnp.asarray(u0).at[free_idx].set(z[n:]) if free else jnp.asarray(u0)
        parts = [plant.f(t, x, u, p)]
        if out_idx:
            parts.append(plant.g(t, x, u, p)[jnp.asarray(out_idx)] - out_val)
        if st_idx:
            parts.append(x[jnp.asarray(st_idx)] - st_val)
        return jnp.concatenate(parts)

    return lambda z: (residual(z), jax.jacfwd(residual)(z))


def _newton(res_jac, z, F, J, atol, max_iter):
    """Damped Newton (least-squares steps, halved until ``|F|`` decreases); return ``(z, F, J, iterations)``."""
    it = 0
    while np.max(np.abs(F)) > atol and it < max_iter and np.all(np.isfinite(J)):
        it += 1
        dz = -np.linalg.lstsq(J, F, rcond=None)[0]
        norm0, step = np.linalg.norm(F), 1.0
        for _ in range(30):
            # accept a point only where both F and its Jacobian are finite (e.g. not sqrt at 0)
            Fn, Jn = (np.asarray(a) for a in res_jac(z + step * dz))
            if np.linalg.norm(Fn) < norm0 and np.all(np.isfinite(Jn)):
                break
            step *= 0.5
        else:
            break  # no decrease along the Newton direction: a local minimum of |F| or a singular J
        z, F, J = z + step * dz, Fn, Jn
    return z, F, J, it


def _not_converged(F, J, it, labels, atol, max_iter) -> SimulationError:
    """The error saying where the residual is largest and what to try."""
    resid = float(np.max(np.abs(F)))
    worst = labels[int(np.argmax(np.abs(F)))]
    rank = np.linalg.matrix_rank(J) if np.all(np.isfinite(J)) else -1
    why = (f"the Jacobian has rank {rank} < {min(J.shape)} (no unique equilibrium: check free_inputs "
           "and fix_outputs)" if 0 <= rank < min(J.shape) else
           "Newton stalled: try a better x_guess" if it < max_iter else "try a larger max_iter")
    return SimulationError(f"find_operating_point did not converge after {it} iterations: max |F| = "
                           f"{resid:.3g} > atol = {atol:g}, largest at {worst!r}; {why}")

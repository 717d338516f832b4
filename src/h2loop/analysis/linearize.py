"""Linearisation of any plant at an operating point by automatic differentiation.

Around ``(x0, u0)``, with ``δx = x − x0``, ``δu = u − u0``::

    dδx/dt = A δx + B δu,    δy = C δx + D δu,
    A = ∂f/∂x, B = ∂f/∂u, C = ∂g/∂x, D = ∂g/∂u        (jax.jacfwd, exact to rounding)

The steady-state gain is ``G(0) = D − C A⁻¹ B`` and the frequency response ``G(jω) = C (jωI − A)⁻¹ B + D``.
:meth:`LinearSystem.to_statespace` exports to python-control (an optional dependency:
``pip install control``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import H2loopError, ParameterError, UnknownNameError
from ..core.plant import AbstractPlant
from ..core.variable import Variable

__all__ = ["LinearSystem", "linearize", "steady_state_gain", "frequency_response"]


@dataclasses.dataclass(frozen=True)
class LinearSystem:
    """A linear state-space model ``(A, B, C, D)`` with named signals and the operating point it is taken at.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        Shapes (n, n), (n, m), (p, n), (p, m); deviation variables in SI units.
    states, inputs, outputs : tuple of Variable
        Names and units.
    x0, u0, y0 : numpy.ndarray
        The operating point (absolute values).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[Variable, ...]
    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    x0: np.ndarray
    u0: np.ndarray
    y0: np.ndarray

    @property
    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` [1/s]."""
        return np.linalg.eigvals(self.A)

    def steady_state_gain(self) -> np.ndarray:
        """``D − C A⁻¹ B`` (see :func:`steady_state_gain`)."""
        return steady_state_gain(self)

    def frequency_response(self, w) -> np.ndarray:
        """``G(jω)`` at angular frequencies ``w`` [rad/s] (see :func:`frequency_response`)."""
        return frequency_response(self, w)

    def to_statespace(self):
        """The same model as a python-control ``StateSpace`` with the signal names (requires ``control``)."""
        try:
            import control
        except ImportError:  # pragma: no cover - depends on the environment
            raise H2loopError("LinearSystem.to_statespace needs python-control, an optional dependency: "
                              "pip install control") from None
        return control.ss(self.A, self.B, self.C, self.D, states=[v.name for v in self.states],
                          inputs=[v.name for v in self.inputs], outputs=[v.name for v in self.outputs])


def _lookup(plant, name):
    for kind, vs in (("output", plant.outputs), ("state", plant.states)):
        for i, v in enumerate(vs):
            if name in (v.name, v.label):
                return kind, i, v
    raise UnknownNameError("output or state", name,
                           [v.name for v in plant.outputs] + [v.name for v in plant.states])


def linearize(plant: AbstractPlant, x0, u0=None, params=None, *, t: float = 0.0,
              outputs: Sequence[str] | None = None) -> LinearSystem:
    """Linearise ``plant`` at ``(x0, u0)`` by ``jax.jacfwd``.

    Parameters
    ----------
    plant : AbstractPlant
        Any plant.
    x0 : array_like, shape (n_states,), or OperatingPoint
        States at the operating point; an :class:`~h2loop.analysis.OperatingPoint` supplies ``u0`` too.
    u0 : array_like, shape (n_inputs,)
        Inputs at the operating point (required unless ``x0`` is an operating point).
    params : pytree, optional
        Plant parameters; default ``plant.params``.
    t : float
        Time of evaluation [s].
    outputs : sequence of str, optional
        Outputs of the linear model, by name or label, each an output or a state of the plant. Default: the
        plant's outputs, or its states when it declares none.

    Returns
    -------
    LinearSystem

    See Also
    --------
    find_operating_point : the equilibrium to linearise at.
    steady_state_gain, frequency_response : what the linear model gives.

    Examples
    --------
    Two cascaded lags ``x' = -x + u``, ``z' = -2z + 2x`` (``h2loop.connect``), observed at ``z``:

    >>> import h2loop
    >>> from h2loop.analysis import linearize, steady_state_gain
    >>> from h2loop.models import LinearPlant
    >>> a = LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")])
    >>> b = LinearPlant([[-2.0]], [[2.0]], states=[("z", "-")], inputs=[("w", "-")])
    >>> ab = h2loop.connect({"a": a, "b": b}, [("a.x", "b.w")])
    >>> sys = linearize(ab, [0.0, 0.0], [0.0], outputs=["b.z"])
    >>> sys.A.tolist(), sys.B.tolist(), sys.C.tolist()
    ([[-1.0, 0.0], [2.0, -2.0]], [[1.0], [0.0]], [[0.0, 1.0]])
    >>> steady_state_gain(sys).tolist()
    [[1.0]]
    """
    if hasattr(x0, "x") and hasattr(x0, "u"):
        x0, u0 = x0.x, x0.u if u0 is None else u0
    p = plant.params if params is None else params
    n, m = len(plant.states), len(plant.inputs)
    if u0 is None:
        raise ParameterError("u0", None, f"{m} input values (or pass an OperatingPoint as x0)")
    x0 = _checked(x0, n, "x0")
    u0 = _checked(u0, m, "u0")
    sel, out_i, st_i, order = _selection(plant, outputs)

    def y(x, u):
        return jnp.concatenate([plant.g(t, x, u, p)[out_i], x[st_i]])[order]

    def f(x, u):
        return plant.f(t, x, u, p)

    # one compiled function (cheaper than dispatching every primitive of f and g eagerly)
    jac = jax.jit(lambda x, u: (jax.jacfwd(f, argnums=(0, 1))(x, u), jax.jacfwd(y, argnums=(0, 1))(x, u),
                                y(x, u)))
    (A, B), (C, D), y0 = jax.tree_util.tree_map(np.asarray, jac(jnp.asarray(x0), jnp.asarray(u0)))
    for name, M in (("A", A), ("B", B), ("C", C), ("D", D)):
        if not np.all(np.isfinite(M)):
            raise ParameterError(f"Jacobian {name}", "non-finite entries",
                                 "finite derivatives at the operating point",
                                 hint="f or g is not differentiable there (e.g. at a clip or sqrt(0))")
    return LinearSystem(A=A, B=B.reshape(n, m), C=C.reshape(-1, n), D=D.reshape(-1, m),
                        states=tuple(plant.states), inputs=tuple(plant.inputs),
                        outputs=tuple(v for _, _, v in sel), x0=x0, u0=u0, y0=y0)


def _selection(plant, outputs):
    """The outputs asked for, ``(kind, index, Variable)`` each, with the gather that lists them in that order:
    ``y = [g[out_i], x[st_i]][order]``."""
    if outputs is None:
        sel = [("output", i, v) for i, v in enumerate(plant.outputs)] or \
              [("state", i, v) for i, v in enumerate(plant.states)]
    else:
        sel = [_lookup(plant, name) for name in outputs]
    out_i = jnp.asarray([i for k, i, _ in sel if k == "output"], dtype=int)
    st_i = jnp.asarray([i for k, i, _ in sel if k == "state"], dtype=int)
    # y = [g[out_i], x[st_i]][order] lists the selection in the order asked for
    n_out, seen = len(out_i), {"output": 0, "state": 0}
    order = []
    for k, _, _ in sel:
        order.append(seen[k] + (n_out if k == "state" else 0))
        seen[k] += 1
    order = jnp.asarray(order, dtype=int)
    return sel, out_i, st_i, order


def _checked(v, n, name):
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ParameterError(name, a.tolist(), f"{n} finite numbers")
    return a


def _abcd(sys):
    if isinstance(sys, LinearSystem):
        return sys.A, sys.B, sys.C, sys.D
    try:
        A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in sys)
    except (TypeError, ValueError):
        raise ParameterError("sys", type(sys).__name__, "a LinearSystem or a tuple (A, B, C, D)") from None
    return A, B, C, D


def steady_state_gain(sys) -> np.ndarray:
    """Steady-state gain ``G(0) = D − C A⁻¹ B`` of a :class:`LinearSystem` or ``(A, B, C, D)`` tuple.

    Raises :class:`~h2loop.core.ParameterError` when ``A`` is singular (an integrator: infinite DC gain).
    """
    A, B, C, D = _abcd(sys)
    if np.linalg.matrix_rank(A) < A.shape[0]:
        raise ParameterError("A", "singular", "an invertible A (no pure integrator)",
                             hint="the steady-state gain is infinite; use frequency_response at small w")
    return D - C @ np.linalg.solve(A, B)


def frequency_response(sys, w) -> np.ndarray:
    """``G(jω) = C (jωI − A)⁻¹ B + D`` at angular frequencies ``w`` [rad/s].

    Returns a complex array of shape ``(len(w), p, m)``, frequency first, so that
    ``h2loop.analysis.rga(frequency_response(sys, w))`` is the RGA at each frequency (python-control's
    ``frequency_response(...).complex`` has the frequency last: ``np.moveaxis(·, -1, 0)`` converts).
    """
    A, B, C, D = _abcd(sys)
    w = np.atleast_1d(np.asarray(w, dtype=float))
    if w.ndim != 1 or not np.all(np.isfinite(w)):
        raise ParameterError("w", w.tolist(), "a 1-D array of finite angular frequencies [rad/s]")
    n = A.shape[0]
    eye = np.eye(n)
    out = np.empty((len(w), C.shape[0], B.shape[1]), dtype=complex)
    for k, wk in enumerate(w):
        out[k] = C @ np.linalg.solve(1j * wk * eye - A, B) + D
    return out

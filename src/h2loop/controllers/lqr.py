"""Linear-quadratic regulators: design (``lqr``, ``dlqr``) and a sampled LQR tracking controller.

Continuous time (python-control ``lqr``): minimise ``J = ∫ (xᵀQx + uᵀRu + 2xᵀNu) dt`` for ``dx/dt = Ax + Bu``;
``S`` solves the algebraic Riccati equation ``AᵀS + SA - (SB + N) R⁻¹ (BᵀS + Nᵀ) + Q = 0`` and
``K = R⁻¹ (BᵀS + Nᵀ)``; ``E`` are the closed-loop eigenvalues of ``A - BK``.

Discrete time (python-control ``dlqr``): ``J = Σ (x_kᵀQx_k + u_kᵀRu_k + 2x_kᵀNu_k)`` for ``x_{k+1} = Ax_k +
Bu_k``;
``S = AᵀSA - (AᵀSB + N)(BᵀSB + R)⁻¹(BᵀSA + Nᵀ) + Q`` and ``K = (BᵀSB + R)⁻¹ (BᵀSA + Nᵀ)``.

Both solve the Riccati equation with :func:`scipy.linalg.solve_continuous_are` / ``solve_discrete_are``
(design is done once, in Python, not under jit). Seed 001 (Maghfiroh et al. 2020, eq. 3) uses ``J = ∫ xᵀQx +
uᵀRu``; its published gain ``K = [1.97 0.14]`` is exactly the *continuous-time* LQR of its eq. (1) with
``Q = diag(0.0549, 0.0084)``, ``R = 1`` (see ``docs/controllers.md`` and :func:`inverse_lqr_siso`).

:class:`LQRTracking` is the sampled state feedback with reference tracking, either by the static feed-forward
``u = N_r r - K x`` (``N_r = 1 / (C (I - A + BK)⁻¹ B)`` for a discrete design) or with integral action
``u = N_r r - K x + k_i z``, ``z_{k+1} = z_k + Ts (r_k - y_k)`` (from a design on the augmented system).
The state ``x`` is read from measurements by name; a name ``"<m>@prev"`` means the previous sample of
measurement ``m``, kept in the controller's state (the delayed-output state of an identified ARX model).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.controller import AbstractController
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.variable import Variable
from .units import per_second, ratio

__all__ = ["lqr", "dlqr", "tracking_gain", "inverse_lqr_siso", "LQRTracking"]


def _mats(A, B, Q, R, N):
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    if A.shape != (n, n):
        raise ParameterError("A", A.tolist(), "a square matrix")
    B = np.asarray(B, dtype=float).reshape(n, -1)
    m = B.shape[1]
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    R = np.atleast_2d(np.asarray(R, dtype=float))
    if Q.shape != (n, n) or not np.allclose(Q, Q.T) or np.min(np.linalg.eigvalsh(Q)) < -1e-12:
        raise ParameterError("Q", Q.tolist(), f"a symmetric positive semi-definite {n}x{n} matrix")
    if R.shape != (m, m) or not np.allclose(R, R.T) or np.min(np.linalg.eigvalsh(R)) <= 0:
        raise ParameterError("R", R.tolist(), f"a symmetric positive definite {m}x{m} matrix")
    N = np.zeros((n, m)) if N is None else np.asarray(N, dtype=float).reshape(n, m)
    return A, B, Q, R, N


def lqr(A, B, Q, R, N=None):
    """Continuous-time LQR: ``(K, S, E)`` as python-control's ``lqr`` returns them.

    Parameters
    ----------
    A, B : array_like
        System matrices of ``dx/dt = Ax + Bu``, shapes (n, n) and (n, m).
    Q, R : array_like
        State (n, n, PSD) and input (m, m, PD) weights.
    N : array_like, optional
        Cross weight (n, m).

    Returns
    -------
    K : ndarray (m, n)
        Gain of ``u = -K x``.
    S : ndarray (n, n)
        Stabilising solution of the Riccati equation.
    E : ndarray (n,)
        Eigenvalues of ``A - BK``.

    See Also
    --------
    dlqr : the discrete-time design.
    LQRTracking : state feedback with integral action, designed by this.

    Examples
    --------
    The scalar plant ``x' = a x + b u`` has the Riccati solution ``S = r (a + sqrt(a² + b² q / r)) / b²``; for
    ``a = b = r = 1``, ``q = 3`` it is ``S = 1 + 2 = 3``, so ``K = b S / r = 3`` and the closed-loop pole is
    ``a - b K = -2``:

    >>> from h2loop.controllers.lqr import lqr
    >>> K, S, E = lqr([[1.0]], [[1.0]], [[3.0]], [[1.0]])
    >>> K.round(12).tolist(), S.round(12).tolist(), E.real.round(12).tolist()
    ([[3.0]], [[3.0]], [-2.0])

    With ``a = 0`` it is python-control's textbook check ``S = sqrt(q r)``:

    >>> bool(abs(lqr([[0.0]], [[1.0]], [[4.0]], [[9.0]])[1][0, 0] - 6.0) < 1e-12)
    True
    """
    A, B, Q, R, N = _mats(A, B, Q, R, N)
    S = _riccati("solve_continuous_are", A, B, Q, R, N)
    K = np.linalg.solve(R, B.T @ S + N.T)
    return K, S, np.linalg.eigvals(A - B @ K)


def dlqr(A, B, Q, R, N=None):
    """Discrete-time LQR: ``(K, S, E)`` as python-control's ``dlqr`` returns them (parameters as :func:`lqr`,
    for ``x_{k+1} = A x_k + B u_k``).

    See Also
    --------
    lqr : the continuous-time design.

    Examples
    --------
    For the scalar ``x_{k+1} = x_k + u_k`` with ``q = r = 1`` the Riccati equation ``S = S - S² / (S + 1) + 1``
    reduces to ``S² = S + 1``: ``S`` is the golden ratio ``φ = (1 + √5) / 2``, the gain ``K = S / (S + 1) =
    1 / φ`` and the closed-loop pole ``1 - K = 1 / φ²``:

    >>> import math
    >>> from h2loop.controllers.lqr import dlqr
    >>> K, S, E = dlqr([[1.0]], [[1.0]], [[1.0]], [[1.0]])
    >>> phi = (1 + math.sqrt(5)) / 2
    >>> [bool(abs(v - w) < 1e-12) for v, w in ((S[0, 0], phi), (K[0, 0], 1 / phi), (E[0].real, phi ** -2))]
    [True, True, True]
    """
    A, B, Q, R, N = _mats(A, B, Q, R, N)
    S = _riccati("solve_discrete_are", A, B, Q, R, N)
    K = np.linalg.solve(B.T @ S @ B + R, B.T @ S @ A + N.T)
    return K, S, np.linalg.eigvals(A - B @ K)


def _riccati(solver: str, A, B, Q, R, N):
    """The stabilising Riccati solution by ``scipy.linalg.<solver>``, or a ParameterError saying why not."""
    import scipy.linalg  # imported on use: it costs 0.7 s at start-up

    try:
        return getattr(scipy.linalg, solver)(A, B, Q, R, s=N)
    except (np.linalg.LinAlgError, ValueError) as e:
        raise ParameterError("(A, B, Q)", "no stabilising solution", "a stabilisable (A, B) and detectable "
                             "(Q, A)", str(e)) from None


def tracking_gain(A, B, C, K, discrete=True):
    """Feed-forward gain ``N_r`` making the DC gain from ``r`` to ``y = Cx`` one under ``u = N_r r - Kx``.

    ``N_r = 1 / (C (I - A + BK)⁻¹ B)`` (discrete) or ``-1 / (C (A - BK)⁻¹ B)`` (continuous), SISO.
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, 1)
    C = np.asarray(C, dtype=float).reshape(1, n)
    K = np.asarray(K, dtype=float).reshape(1, n)
    Acl = A - B @ K
    dc = C @ np.linalg.solve(np.eye(n) - Acl, B) if discrete else -C @ np.linalg.solve(Acl, B)
    if abs(dc.item()) < 1e-14:
        raise ParameterError("K", K.tolist(), "a gain whose closed loop has a non-zero DC gain")
    return 1.0 / dc.item()


def inverse_lqr_siso(A, B, K, omegas=None, discrete=False):
    """Inverse-LQR test of a SISO gain: is ``K`` optimal for some ``Q >= 0``, ``R = 1``?

    Kalman's condition (continuous time): ``K`` is optimal iff ``A - BK`` is Hurwitz and the return difference
    satisfies ``|1 + K (jωI - A)⁻¹ B| >= 1`` for all ω. For discrete time the analogue on the unit circle is
    ``(R + BᵀSB) |1 + K (e^{jω}I - A)⁻¹ B|² >= R``, which needs S; here the weaker necessary check
    (closed-loop stability) is returned together with the minimum of ``|1 + L|`` for information.

    Returns
    -------
    dict
        ``stable`` (bool), ``min_return_difference`` (float), ``optimal`` (bool, continuous time only).
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, 1)
    K = np.asarray(K, dtype=float).reshape(1, n)
    E = np.linalg.eigvals(A - B @ K)
    w = np.logspace(-4, 4, 4001) if omegas is None else np.asarray(omegas, dtype=float)
    pts = np.exp(1j * np.linspace(0, np.pi, 4001)) if discrete else 1j * w
    L = np.array([(K @ np.linalg.solve(s * np.eye(n) - A, B)).item() for s in pts])
    rd = float(np.min(np.abs(1 + L)))
    stable = bool(np.all(np.abs(E) < 1)) if discrete else bool(np.all(E.real < 0))
    return {"stable": stable, "min_return_difference": rd,
            "optimal": (stable and rd >= 1 - 1e-9) if not discrete else None, "eigenvalues": E}


class LQRTracking(AbstractController):
    """Sampled LQR state feedback with reference tracking (feed-forward or integral action), output limits.

    ``u_k = clip(N_r r_k - K x_k + k_i z_k, u_min, u_max)`` with ``z_{k+1} = z_k + Ts (r_k - y_k)`` (frozen
    while
    the output is limited in the winding direction). ``k_i = 0`` gives pure feed-forward tracking.

    Parameters
    ----------
    K : array_like, shape (n,)
        State-feedback gain (SISO).
    state_names : sequence of str
        The n measured states by name; ``"<name>@prev"`` is the previous sample of ``<name>``.
    measurement, reference : str
        Tracked output and set-point signal names.
    output : str or Variable
        Written signal.
    sample_time : float
        Ts [s].
    nr : float
        Feed-forward gain N_r.
    ki : float
        Integral gain (of the integrated error, per second).
    u_min, u_max : float
        Output limits.
    measurement_unit : str
        Unit of the tracked measurement, for the units of the declared parameters (:attr:`parameters`:
        ``ki`` [output unit/(measurement unit s)], ``u_min``, ``u_max``). ``K`` and ``N_r`` are not declared:
        N_r follows from K (:func:`tracking_gain`), so a system builds both together.
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    state_names: tuple = eqx.field(static=True)
    measurement: str = eqx.field(static=True)
    reference: str = eqx.field(static=True)
    parameters: tuple = eqx.field(static=True)

    def __init__(self, K, state_names, measurement, reference, output, sample_time, *, nr=1.0, ki=0.0,
                 u_min=-np.inf, u_max=np.inf, measurement_unit="-"):
        K = np.asarray(K, dtype=float).reshape(-1)
        if K.size != len(state_names):
            raise ParameterError("K", K.tolist(), f"{len(state_names)} gains, one per state")
        if not sample_time > 0:
            raise ParameterError("sample_time", sample_time, "(0, inf) s")
        if not u_min < u_max:
            raise ParameterError("u_min", u_min, f"below u_max = {u_max}")
        self.params = {"K": jnp.asarray(K), "nr": jnp.asarray(float(nr)), "ki": jnp.asarray(float(ki)),
                       "u_min": jnp.asarray(float(u_min)), "u_max": jnp.asarray(float(u_max))}
        self.sample_time = float(sample_time)
        self.outputs = (output if isinstance(output, Variable) else Variable(output),)
        self.state_names = tuple(state_names)
        self.measurement, self.reference = measurement, reference
        u = self.outputs[0].unit
        self.parameters = (Param("ki", per_second(u, measurement_unit)), Param("u_min", ratio(u, "-")),
                           Param("u_max", ratio(u, "-")))

    def _prev_names(self):
        return tuple(n[:-5] for n in self.state_names if n.endswith("@prev"))

    def tracks(self) -> dict:
        return {self.reference: self.measurement}

    def init(self, p):
        return {"z": jnp.zeros(()), "prev": jnp.zeros((len(self._prev_names()),)),
                "started": jnp.zeros((), dtype=bool)}

    def step(self, t, y, r, state, p):
        prev_names = self._prev_names()
        now = jnp.stack([jnp.asarray(y[n], dtype=float) for n in prev_names]) if prev_names \
            else jnp.zeros((0,))
        prev = jnp.where(state["started"], state["prev"], now)
        j = {n: i for i, n in enumerate(prev_names)}
        x = jnp.stack([prev[j[n[:-5]]] if n.endswith("@prev") else y[n] for n in self.state_names])
        e = r[self.reference] - y[self.measurement]
        v = p["nr"] * r[self.reference] - p["K"] @ x + p["ki"] * state["z"]
        u = jnp.clip(v, p["u_min"], p["u_max"])
        winding = ((v > p["u_max"]) & (e * p["ki"] > 0)) | ((v < p["u_min"]) & (e * p["ki"] < 0))
        z = jnp.where(winding, state["z"], state["z"] + self.sample_time * e)
        return {self.outputs[0].name: u}, {"z": z, "prev": now, "started": jnp.ones((), dtype=bool)}

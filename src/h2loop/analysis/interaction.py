"""Interaction and controllability measures of a gain matrix: RGA, condition number, MRI, Niederlinski index.

For a gain matrix ``G`` (p outputs × m inputs; steady state or ``G(jω)`` at one frequency):

* relative gain array (Bristol 1966; Skogestad & Postlethwaite 2005, eq. 3.69 and §3.4 for non-square
  plants): ``Λ(G) = G ∘ (G⁺)ᵀ``, ``∘`` the element-wise product and ``G⁺`` the (pseudo-)inverse. For a
  2×2 matrix ``λ11 = 1 / (1 − g12 g21 / (g11 g22))``. Rows and columns of a square RGA sum to 1.
* RGA number of a pairing (S&P eq. 3.71): ``‖Λ(G) − I‖_sum``, the sum of the absolute values, with ``G``'s
  columns ordered so that the pairing is the diagonal.
* condition number ``γ(G) = σ̄(G) / σ_(G)`` (S&P eq. 3.64), ``σ`` the singular values; ∞ when singular.
* Morari resiliency index ``MRI = σ_(G)`` (Morari 1983), the smallest singular value: large is better.
* Niederlinski index ``NI = det G / ∏ g_ii`` (Niederlinski 1971; S&P Theorem 10.7): with integral action in
  every loop, a pairing with ``NI < 0`` is unstable for any tuning (for 2×2 also ``NI > 0`` ⇔ ``λ11 > 0``).
* scaling (S&P §1.4): ``G_s = D_e⁻¹ G D_u`` with ``D_u`` the largest expected input changes and ``D_e`` the
  largest allowed output changes (or nominal values, for "relative" gains).

:func:`finite_difference_gains` computes the relative gain matrix of a steady-state map by central
differences, ``g_ij = (y_i(u0 (1 + h e_j)) − y_i(u0 (1 − h e_j))) / (2 h y_i(u0))``, as in the reformer
study (reformer reference spec §11). :func:`rank_pairings` enumerates every assignment of the outputs to
distinct inputs and ranks them by these measures.

All functions take and return numpy arrays; none needs jit (they run once per study).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence

import numpy as np

from ..core.errors import ParameterError

__all__ = [
    "rga",
    "rga_number",
    "singular_values",
    "condition_number",
    "mri",
    "scale",
    "niederlinski",
    "rank_pairings",
    "finite_difference_gains",
    "RANKING_KEYS",
]

RANKING_KEYS = ("condition_number", "mri", "rga_number")


def _matrix(G, name="G", *, stack=False, square=False) -> np.ndarray:
    """Validate a gain matrix (or a stack of them along the first axis, when ``stack``)."""
    try:
        G = np.asarray(G)
        if not np.iscomplexobj(G):
            G = G.astype(float)
    except (TypeError, ValueError):
        raise ParameterError(name, G, "a numeric matrix") from None
    ok_ndim = (2, 3) if stack else (2,)
    if G.ndim not in ok_ndim or 0 in G.shape:
        valid = "a non-empty matrix (outputs × inputs)" + (" or a stack (frequencies × outputs × inputs)"
                                                            if stack else "")
        raise ParameterError(f"{name} shape", G.shape, valid)
    if not np.all(np.isfinite(G)):
        raise ParameterError(name, G.tolist(), "finite numbers")
    if square and G.shape[-1] != G.shape[-2]:
        raise ParameterError(f"{name} shape", G.shape, "a square matrix (as many inputs as outputs)")
    return G


def rga(G) -> np.ndarray:
    """Relative gain array ``Λ = G ∘ (G⁺)ᵀ`` (pseudo-inverse for non-square ``G``).

    Parameters
    ----------
    G : array_like, shape (p, m) or (k, p, m)
        Gain matrix, or a stack of ``k`` frequency-response matrices ``G(jω_k)`` (complex allowed).

    Returns
    -------
    numpy.ndarray
        Same shape as ``G``; complex when ``G`` is. Take ``abs`` for the magnitudes usually plotted.

    See Also
    --------
    rga_number : the distance of a pairing's RGA from the identity.
    h2loop.analysis.frequency_response : the stack of ``G(jω)`` whose RGA is taken over frequency.

    Examples
    --------
    For a 2×2 gain ``[[a, b], [c, d]]`` the RGA is ``[[λ, 1 − λ], [1 − λ, λ]]`` with
    ``λ = a d / (a d − b c)``; for ``[[1, 2], [3, 4]]``, ``λ = 4 / (4 − 6) = −2`` (a negative diagonal: pair
    the off-diagonal instead, whose relative gain is 3):

    >>> from h2loop.analysis import rga
    >>> rga([[1.0, 2.0], [3.0, 4.0]]).round(12).tolist()
    [[-2.0, 3.0], [3.0, -2.0]]

    Rows and columns of an RGA sum to one; a diagonal plant has the identity:

    >>> rga([[2.0, 0.0], [0.0, 5.0]]).tolist()
    [[1.0, 0.0], [0.0, 1.0]]
    """
    G = _matrix(G, stack=True)
    return G * np.swapaxes(np.linalg.pinv(G), -1, -2)


def rga_number(G, pairing: Sequence[int] | None = None) -> float | np.ndarray:
    """RGA number ``‖Λ(G[:, pairing]) − I‖_sum`` (S&P eq. 3.71); small means little interaction.

    Parameters
    ----------
    G : array_like, shape (n, n) or (k, n, n)
        Square gain matrix (or a stack over frequency).
    pairing : sequence of int, optional
        ``pairing[i]`` is the input (column) paired with output ``i``; default the diagonal.
    """
    G = _matrix(G, stack=True, square=True)
    G = G[..., list(_pairing(pairing, G.shape[-1], G.shape[-1]))]
    d = np.abs(rga(G) - np.eye(G.shape[-1])).sum(axis=(-1, -2))
    return float(d) if np.ndim(d) == 0 else d


def singular_values(G) -> np.ndarray:
    """Singular values of ``G`` (or of each matrix of a stack), largest first."""
    return np.linalg.svd(_matrix(G, stack=True), compute_uv=False)


def condition_number(G) -> float | np.ndarray:
    """Condition number ``σ̄/σ_``; a float, or an array for a stack.

    ∞ for a rank-deficient ``G`` (``σ_ ≤ σ̄ · max(p, m) · ε``, numpy's ``matrix_rank`` tolerance).
    """
    G = _matrix(G, stack=True)
    s = singular_values(G)
    smax, smin = s[..., 0], s[..., -1]
    singular = smin <= smax * max(G.shape[-2:]) * np.finfo(float).eps
    c = np.where(singular, np.inf, smax / np.where(singular, 1.0, smin))
    return float(c) if np.ndim(c) == 0 else c


def mri(G) -> float | np.ndarray:
    """Morari resiliency index: the smallest singular value ``σ_(G)`` (of each matrix of a stack)."""
    s = singular_values(G)[..., -1]
    return float(s) if np.ndim(s) == 0 else s


def scale(G, input_scale=None, output_scale=None) -> np.ndarray:
    """Scaled gain matrix ``G_s = D_e⁻¹ G D_u`` (S&P §1.4).

    Parameters
    ----------
    G : array_like, shape (p, m) or (k, p, m)
        Unscaled gains (output units per input unit).
    input_scale : array_like, shape (m,), optional
        ``D_u``'s diagonal: the largest expected (or nominal) change of each input, in input units.
    output_scale : array_like, shape (p,), optional
        ``D_e``'s diagonal: the largest allowed (or nominal) change of each output, in output units.
    """
    G = _matrix(G, stack=True)
    p, m = G.shape[-2:]
    du = np.ones(m) if input_scale is None else _scale_vector(input_scale, m, "input_scale")
    de = np.ones(p) if output_scale is None else _scale_vector(output_scale, p, "output_scale")
    return G * du[None, :] / de[:, None]


def _scale_vector(v, n, name):
    v = np.asarray(v, dtype=float).reshape(-1)
    if v.shape != (n,) or not np.all(np.isfinite(v)) or np.any(v == 0):
        raise ParameterError(name, v.tolist(), f"{n} finite non-zero numbers")
    return v


def niederlinski(G, pairing: Sequence[int] | None = None) -> float:
    """Niederlinski index ``det G / ∏ g_ii`` of a square ``G`` with the given pairing.

    Parameters
    ----------
    G : array_like, shape (n, n)
        Steady-state gain matrix.
    pairing : sequence of int, optional
        ``pairing[i]`` is the input paired with output ``i``; default the diagonal.

    Returns
    -------
    float
        ``NI``; ``nan`` when a paired gain is zero (the index is undefined).
    """
    G = _matrix(G, square=True)
    G = G[:, list(_pairing(pairing, G.shape[0], G.shape[1]))]
    d = np.prod(np.diag(G))
    return float(np.linalg.det(G) / d) if d != 0 else float("nan")


def _pairing(pairing, n_out, n_in) -> tuple[int, ...]:
    if pairing is None:
        return tuple(range(n_out))
    pr = tuple(int(i) for i in pairing)
    if len(pr) != n_out or len(set(pr)) != n_out or not all(0 <= i < n_in for i in pr):
        raise ParameterError("pairing", list(pairing),
                             f"{n_out} distinct input indices in [0, {n_in - 1}], one per output")
    return pr


def rank_pairings(G, input_names: Sequence[str] | None = None, output_names: Sequence[str] | None = None,
                  *, by: str = "condition_number") -> list[dict]:
    """Every assignment of the ``p`` outputs to ``p`` distinct inputs of ``G`` (p × m, m ≥ p), ranked.

    For 2 outputs and 6 inputs there are 6·5 = 30 ordered structures. For each, the square subsystem
    ``S = G[:, inputs]`` (columns ordered as paired with the outputs) gives ``λ11`` (``Λ(S)[0, 0]``), the
    diagonal of ``Λ(S)``, the RGA number, the Niederlinski index, the condition number and the MRI.

    Ranking rule: first the structures that pass the necessary conditions for decentralised integral
    control (every paired relative gain ``λ_ii > 0`` and ``NI > 0``; ``viable``), then the others; within
    each group by ``by``: ascending condition number (default), descending MRI, or ascending RGA number;
    ties by ascending RGA number (CN and MRI do not depend on which output goes with which of the chosen
    inputs, the RGA number does), then the enumeration order (lexicographic in the input indices).

    Parameters
    ----------
    G : array_like, shape (p, m)
        Gain matrix, scaled as the comparison should be (see :func:`scale`).
    input_names, output_names : sequence of str, optional
        Names; default ``u1..``, ``y1..``.
    by : {"condition_number", "mri", "rga_number"}
        Measure that orders structures within the viable and non-viable groups.

    Returns
    -------
    list of dict
        Best first; keys ``rank`` (1-based), ``inputs`` (input names in output order), ``input_indices``,
        ``pairing`` (tuple of ``"output<-input"``), ``lambda11``, ``rga_diagonal``, ``rga_number``,
        ``niederlinski``, ``condition_number``, ``mri``, ``viable``. ``pandas.DataFrame(result)`` makes a
        table.
    """
    G = _matrix(G)
    p, m = G.shape
    if m < p:
        raise ParameterError("G shape", G.shape, "at least as many inputs as outputs (p × m with m ≥ p)")
    ins = _names(input_names, m, "u", "input_names")
    outs = _names(output_names, p, "y", "output_names")
    if by not in RANKING_KEYS:
        raise ParameterError("by", by, " | ".join(RANKING_KEYS))
    rows = []
    for cols in itertools.permutations(range(m), p):
        S = G[:, list(cols)]
        lam = np.diag(rga(S)) if np.linalg.matrix_rank(S) == p else np.full(p, np.nan)
        ni = niederlinski(S)
        rows.append(dict(
            inputs=tuple(ins[j] for j in cols), input_indices=cols,
            pairing=tuple(f"{outs[i]}<-{ins[j]}" for i, j in enumerate(cols)),
            lambda11=float(lam[0]), rga_diagonal=tuple(float(v) for v in lam),
            rga_number=rga_number(S) if np.all(np.isfinite(lam)) else float("inf"),
            niederlinski=ni, condition_number=condition_number(S), mri=mri(S),
            viable=bool(np.all(lam > 0) and ni > 0),
        ))
    sign = -1.0 if by == "mri" else 1.0
    # measures compared to 10 significant digits, so that a column swap (same CN and MRI up to rounding)
    # is a tie
    rows.sort(key=lambda r: (not r["viable"], float(f"{sign * r[by]:.10g}"), r["rga_number"]))
    for k, r in enumerate(rows, 1):
        r["rank"] = k
    return [{"rank": r.pop("rank"), **r} for r in rows]


def _names(names, n, prefix, what):
    if names is None:
        return tuple(f"{prefix}{i + 1}" for i in range(n))
    names = tuple(str(s) for s in names)
    if len(names) != n:
        raise ParameterError(what, list(names), f"{n} names")
    return names


def finite_difference_gains(steady_output: Callable, u0, h: float = 0.01, relative: bool = True, *,
                            scheme: str = "central", y0=None) -> np.ndarray:
    """Gain matrix of a steady-state map ``y_ss(u)`` by finite differences of its input vector.

    Relative (scaled by the nominal values, reformer spec §11)::

        central: g_ij = (y_i(u0 (1 + h e_j)) − y_i(u0 (1 − h e_j))) / (2 h y0_i)
        forward: g_ij = (y_i(u0 (1 + h e_j)) − y0_i) / (h y0_i)        (large-signal steps, e.g. h = 0.1)

    and with ``relative=False`` the absolute steps ``u0 ± h e_j`` and ``(y⁺ − y⁻) / (2h)``.

    Parameters
    ----------
    steady_output : callable
        ``steady_output(u) -> y``: the converged steady outputs (shape (p,)) for inputs ``u`` (shape (m,)).
    u0 : array_like, shape (m,)
        Nominal inputs (non-zero when ``relative``; temperatures in K).
    h : float
        Relative (or absolute) step, > 0.
    relative : bool
        Scale by the nominal values (dimensionless gains) or not.
    scheme : {"central", "forward"}
        Difference scheme.
    y0 : array_like, shape (p,), optional
        ``steady_output(u0)``, when already known (saves one evaluation).

    Returns
    -------
    numpy.ndarray, shape (p, m)
    """
    u0 = np.asarray(u0, dtype=float).reshape(-1)
    if not (np.isfinite(h) and h > 0):
        raise ParameterError("h", h, "a finite step > 0 (e.g. 0.01)")
    if scheme not in ("central", "forward"):
        raise ParameterError("scheme", scheme, "central | forward")
    if not np.all(np.isfinite(u0)) or (relative and np.any(u0 == 0)):
        raise ParameterError("u0", u0.tolist(), "finite nominal inputs" + (", non-zero for relative gains"
                                                                         if relative else ""))

    def call(u):
        y = np.asarray(steady_output(u), dtype=float).reshape(-1)
        if not np.all(np.isfinite(y)):
            raise ParameterError("steady_output(u)", y.tolist(), "finite outputs",
                                 hint=f"the steady state failed to converge at u = {u.tolist()}")
        return y

    need_y0 = relative or scheme == "forward"
    y0 = (call(u0) if y0 is None else np.asarray(y0, dtype=float).reshape(-1)) if need_y0 else None
    if relative and np.any(y0 == 0):
        raise ParameterError("y0", y0.tolist(), "non-zero nominal outputs for relative gains")
    cols = []
    for j in range(len(u0)):
        du = np.zeros_like(u0)
        du[j] = h * u0[j] if relative else h
        if scheme == "central":
            dy = (call(u0 + du) - call(u0 - du)) / (2 * h)
        else:
            dy = (call(u0 + du) - y0) / h
        cols.append(dy / y0 if relative else dy)
    return np.stack(cols, axis=1)

"""Identifiability at the optimum: Gauss-Newton covariance, 95 % confidence intervals, correlations.

With the weighted residuals ``r`` (``m`` of them) and their Jacobian ``J = dr/dtheta`` (``m x n``, physical
units) at the optimum, the residual variance is ``s^2 = r.r / (m - n)`` and the covariance of the estimate
``C = s^2 (J^T J)^-1`` (the Gauss-Newton approximation of the inverse Hessian, e.g. Bates & Watts, *Nonlinear
Regression Analysis*, 1988, sec. 2.3). The 95 % interval is ``theta_i +- t_{0.975, m-n} sqrt(C_ii)``; for a model
linear in its parameters these are the exact least-squares intervals. ``(J^T J)^-1`` is formed from the SVD of
``J`` so that a rank-deficient Jacobian (parameters the data cannot tell apart) gives infinite intervals and a
warning instead of numbers from round-off.
"""

from __future__ import annotations

import numpy as np

__all__ = ["identifiability", "RANK_RTOL", "CORRELATION_LIMIT"]

RANK_RTOL = 1e-8
"""Singular values of the column-scaled Jacobian below this fraction of the largest count as zero."""

CORRELATION_LIMIT = 0.99
"""Pairs correlated beyond this (in magnitude) are reported as practically not identifiable apart."""


def identifiability(keys, theta, r, J) -> dict:
    """Covariance, ``ci95``, correlation and warnings for estimate ``theta`` with residuals ``r``, Jacobian ``J``."""
    from scipy.stats import t as student_t

    theta, r, J = np.asarray(theta, float), np.asarray(r, float), np.asarray(J, float)
    m, n = J.shape
    dof = m - n
    s2 = float(r @ r) / dof
    scale = np.where(np.abs(theta) > 0, np.abs(theta), 1.0)  # columns scaled: the rank test is unit-free
    U, S, Vt = np.linalg.svd(J * scale, full_matrices=False)
    rank_ok = S > RANK_RTOL * (S[0] if S.size and S[0] > 0 else 1.0)
    inv = np.where(rank_ok, 1.0 / np.where(rank_ok, S, 1.0) ** 2, np.inf)
    with np.errstate(invalid="ignore"):
        cov_scaled = (Vt.T * np.where(np.isinf(inv), 0.0, inv)) @ Vt
        cov = s2 * cov_scaled * np.outer(scale, scale)
    warnings = []
    unidentified = set()
    for k in np.flatnonzero(~rank_ok):
        v = Vt[k]
        involved = [keys[i] for i in np.flatnonzero(np.abs(v) > 0.1)]
        unidentified.update(involved)
        warnings.append("not identifiable from these data: " + ", ".join(involved) + " (the residuals do not "
                        "change along a combination of them; fix one or add data that separate them)")
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    for i, key in enumerate(keys):
        if key in unidentified:
            se[i] = np.inf
    tq = float(student_t.ppf(0.975, dof))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, 1.0)
    for i in range(n):
        for j in range(i + 1, n):
            if keys[i] not in unidentified and abs(corr[i, j]) > CORRELATION_LIMIT:
                warnings.append(f"{keys[i]} and {keys[j]} are correlated {corr[i, j]:+.3f}: practically not "
                                "identifiable apart from these data")
    for i, key in enumerate(keys):
        if key not in unidentified and np.isfinite(se[i]) and tq * se[i] > abs(theta[i]) > 0:
            warnings.append(f"{key}: the 95 % interval is wider than the value itself ({theta[i]:.4g} +- "
                            f"{tq * se[i]:.3g}): poorly identified")
    ci = np.stack([theta - tq * se, theta + tq * se], axis=1)
    return {"covariance": cov, "ci95": ci, "std_error": se, "correlation": corr, "residual_variance": s2,
            "dof": dof, "singular_values": S, "warnings": warnings}

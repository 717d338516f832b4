"""What a fit returns: the fitted values with their intervals, the cost, the status and the correlations."""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["FitResult"]


@dataclasses.dataclass(frozen=True, eq=False)
class FitResult:
    """A finished fit.

    Attributes
    ----------
    keys : tuple of str
        The free parameters, in the fit's order.
    values, start : ndarray
        Fitted and start values (physical units of the parameter set).
    ci95 : ndarray, shape (n, 2)
        95 % confidence intervals (Gauss-Newton covariance scaled by the residual variance; see
        :mod:`h2loop.fitting.stats`); infinite where a parameter is not identifiable.
    correlation : ndarray, shape (n, n)
    cost : float
        Weighted sum of squared residuals at the optimum, ``sum(r**2)``.
    iterations : int
        Levenberg-Marquardt steps of the best start.
    status : str
        ``"converged"`` or what stopped the optimiser.
    warnings : list of str
        Identifiability warnings (empty when every parameter is determined by the data).
    """

    keys: tuple[str, ...]
    values: np.ndarray
    start: np.ndarray
    ci95: np.ndarray
    correlation: np.ndarray
    cost: float
    iterations: int
    status: str
    warnings: list
    stats: dict
    problem: object = dataclasses.field(repr=False)
    solution: object = dataclasses.field(repr=False)
    targets: dict = dataclasses.field(default_factory=dict)
    """Scalar targets: ``name -> {"column", "statistic", "target", "fitted"}`` (the statistic at the fit)."""

    def __getitem__(self, key: str) -> float:
        """The fitted value of ``key``."""
        return float(self.values[self.keys.index(key)])

    def target_lines(self) -> list[str]:
        """One line per scalar target: the fitted metric against its target and the misfit (relative, or in
        percentage points for a gain)."""
        lines = []
        for name, t in self.targets.items():
            got, want = t["fitted"], t["target"]
            if "relative to" in t:
                miss = f"{got - want:+.2f} pp"
            else:
                miss = f"{100 * (got - want) / abs(want):+.1f} %" if want else f"{got - want:+.3g}"
            lines.append(f"  target {name}: {got:.4g} (target {want:.4g}, {miss})")
        return lines

    def as_dict(self) -> dict:
        """The content of ``fit.json``."""
        return {
            "parameters": {k: {"value": float(v), "ci95": [float(lo), float(hi)], "start": float(s)}
                           for k, v, (lo, hi), s in zip(self.keys, self.values, self.ci95, self.start, strict=True)},
            "cost": self.cost,
            "iterations": self.iterations,
            "status": self.status,
            "correlation": {"keys": list(self.keys), "matrix": self.correlation.tolist()},
            "residual variance": self.stats["residual_variance"],
            "degrees of freedom": self.stats["dof"],
            "starts": {"count": len(self.solution.costs), "costs": self.solution.costs.tolist()},
            "targets": self.targets,
            "warnings": list(self.warnings),
        }

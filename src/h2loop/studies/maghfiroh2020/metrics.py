"""What the study measures on each run of Maghfiroh et al. (2020), and the published LQR gain's design.

Energy is the plant's ∫u·i dt [J] (reported beside it: ∫u·i⁺ dt, the energy without crediting
regeneration); ISE is ∫e² dt [rpm² s] and, for comparison with the paper's magnitudes, also Σ e_k² over the
0.5 s samples; step_info (MATLAB's names) of the first set point; the load overshoot max |e|/r after the first
load.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from ...analysis.metrics import iae, ise, itae, step_info
from ...controllers.lqr import lqr
from ...models.conveyor import IDENTIFIED_A, IDENTIFIED_B
from ...systems.conveyor import REFERENCE
from .cases import LOAD_TIMES, TESTS

__all__ = ["RunMetrics", "LqrDesign", "measure", "lqr_design"]


@dataclasses.dataclass(frozen=True)
class RunMetrics:
    """The metrics of one test with one controller."""

    energy: float
    """∫u·i dt [J]."""
    ise: float
    """∫e² dt [rpm² s]."""
    energy_without_regeneration: float
    """∫u·i⁺ dt [J]."""
    ise_per_sample: float
    """Σ e_k² over the 0.5 s samples [rpm²]."""
    iae: float
    itae: float
    step: Mapping[str, float]
    """step_info of the first set point (``RiseTime``, ``SettlingTime``, ``Overshoot``, ...)."""
    load_overshoot: float
    """max |e|/r after the first load [%] (NaN in a test without load)."""

    @property
    def settling_time(self) -> float:
        return self.step["SettlingTime"]

    def as_dict(self) -> dict:
        """By MATLAB-like names, as ``summary.json`` writes them."""
        return {"Energy": self.energy, "ISE": self.ise, "Energy without regeneration": self.energy_without_regeneration,
                "ISE per sample": self.ise_per_sample, "IAE": self.iae, "ITAE": self.itae, **self.step,
                "LoadOvershoot": self.load_overshoot}


def measure(traj, test: str) -> RunMetrics:
    """The :class:`RunMetrics` of test ``test``'s trajectory."""
    t, y, r = traj.t, traj["speed [rpm]"], traj[REFERENCE]
    e = r - y
    e_plus = traj["energy without regeneration [J]"]
    changes = np.nonzero(np.diff(r) != 0)[0]
    first = t < (t[changes[0] + 1] - 1e-9 if changes.size else np.inf)
    loaded = t >= LOAD_TIMES[1]
    load = float(np.max(np.abs(e[loaded]) / r[loaded]) * 100.0) if max(TESTS[test][2]) > 0 else float("nan")
    return RunMetrics(float(traj["energy [J]"][-1] - traj["energy [J]"][0]), ise(t, e), float(e_plus[-1] - e_plus[0]),
                      float(np.sum(e[:-1] ** 2)), iae(t, e), itae(t, e),
                      dict(step_info(t[first], y[first], yfinal=float(r[0]))), load)


@dataclasses.dataclass(frozen=True)
class LqrDesign:
    """The published gain's design: the continuous LQR of eq. (1) with Q = diag(0.0549, 0.0084), R = 1."""

    K: tuple[float, float]
    continuous_poles: tuple[float, ...]
    discrete_poles: tuple[float, ...]
    """Eigenvalues of eq. (1) read in discrete time with the published K = [1.97 0.14]."""

    def as_dict(self) -> dict:
        return {"K": list(self.K), "continuous poles": list(self.continuous_poles),
                "discrete poles with K": list(self.discrete_poles)}


def lqr_design() -> LqrDesign:
    K, _, E = lqr(IDENTIFIED_A, IDENTIFIED_B, np.diag([0.0549, 0.0084]), [[1.0]])
    zd = np.linalg.eigvals(IDENTIFIED_A - IDENTIFIED_B @ np.array([[1.97, 0.14]]))
    return LqrDesign(tuple(K[0].tolist()), tuple(np.sort(E.real).tolist()), tuple(np.sort(zd.real).tolist()))

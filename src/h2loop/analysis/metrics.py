"""Performance metrics of responses: ``step_info`` with python-control/MATLAB names, ISE, IAE, ITAE, energy.

``step_info`` follows python-control's ``step_info`` to the letter (oracle in the tests): with ``yfinal`` the
steady-state value, RiseTime is the time from the first sample at ``RiseTimeLimits[0]·yfinal`` to the first at
``RiseTimeLimits[1]·yfinal``; SettlingTime the first sample after the last one with
``|y/yfinal - 1| >= SettlingTimeThreshold``; Overshoot ``100 (max y - yfinal)/yfinal`` in %. For a change
between two levels (a set-point step from a non-zero operating point), :func:`change_info` normalises the
response to 0 → 1 first and reports times from the step.

Integrals use the trapezoidal rule over the logged samples: ``ISE = ∫ e² dt``, ``IAE = ∫ |e| dt``,
``ITAE = ∫ t |e| dt``, ``Energy = ∫ P dt``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["step_info", "change_info", "ise", "iae", "itae", "energy", "integral", "step_metrics"]


def integral(t, f) -> float:
    """Trapezoidal ``∫ f dt`` over the samples."""
    t, f = np.asarray(t, dtype=float), np.asarray(f, dtype=float)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


def ise(t, e) -> float:
    """Integral of the squared error."""
    return integral(t, np.square(e))


def iae(t, e) -> float:
    """Integral of the absolute error."""
    return integral(t, np.abs(e))


def itae(t, e) -> float:
    """Integral of time times the absolute error (time from the first sample)."""
    t = np.asarray(t, dtype=float)
    return integral(t, (t - t[0]) * np.abs(e))


def energy(t, power) -> float:
    """Energy ``∫ P dt`` [J] from a power signal [W]."""
    return integral(t, power)


def step_info(t, y, yfinal=None, SettlingTimeThreshold=0.02, RiseTimeLimits=(0.1, 0.9)) -> dict:
    """Step-response characteristics of samples ``y(t)`` (python-control's algorithm and key names).

    ``yfinal`` defaults to the last sample. Keys: RiseTime, SettlingTime, SettlingMin, SettlingMax,
    Overshoot, Undershoot, Peak, PeakTime, SteadyStateValue. Times are absolute (from ``t``'s origin).
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    inf = float(y[-1] if yfinal is None else yfinal)
    out = dict(RiseTime=np.nan, SettlingTime=np.nan, SettlingMin=np.nan, SettlingMax=np.nan,
               Overshoot=np.nan, Undershoot=np.nan, Peak=np.inf, PeakTime=np.inf, SteadyStateValue=np.nan)
    if not np.isfinite(inf) or inf == 0:
        return out
    sgn = np.sign(inf)
    lo = np.nonzero(sgn * (y - RiseTimeLimits[0] * inf) >= 0)[0]
    hi = np.nonzero(sgn * (y - RiseTimeLimits[1] * inf) >= 0)[0]
    if lo.size and hi.size:
        out["RiseTime"] = float(t[hi[0]] - t[lo[0]])
        tail = y[hi[0]:]
        out["SettlingMin"] = float(min(tail.min(), inf))
        out["SettlingMax"] = float(max(tail.max(), inf))
    outside = np.nonzero(np.abs(y / inf - 1) >= SettlingTimeThreshold)[0]
    settled = 0 if outside.size == 0 else outside[-1] + 1
    if settled < len(t):
        out["SettlingTime"] = float(t[settled])
    dy = abs((sgn * y).max()) - abs(inf)
    out["Overshoot"] = float(abs(100.0 * dy / inf)) if dy > 0 else 0.0
    us = y[(sgn * y).argmin()]
    out["Undershoot"] = float(-100.0 * us / inf) if sgn * us < 0 else 0.0
    k = np.abs(y).argmax()
    out["Peak"], out["PeakTime"] = float(abs(y[k])), float(t[k])
    out["SteadyStateValue"] = inf
    return out


def change_info(t, y, t_step, y_before, y_after, **kw) -> dict:
    """``step_info`` of a change from level ``y_before`` to ``y_after`` starting at ``t_step``.

    The samples from ``t_step`` on are normalised, ``z = (y - y_before)/(y_after - y_before)``, so that
    Overshoot is in % of the change and RiseTime/SettlingTime count from the step.
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    m = t >= t_step - 1e-12
    z = (y[m] - y_before) / (y_after - y_before)
    info = step_info(t[m] - t_step, z, 1.0, **kw)
    info["SettlingMin"] = y_before + info["SettlingMin"] * (y_after - y_before)
    info["SettlingMax"] = y_before + info["SettlingMax"] * (y_after - y_before)
    info["Peak"] = float(y[m][np.abs(z).argmax()])
    info["PeakTime"] = float(info["PeakTime"] + t_step)
    info["SteadyStateValue"] = float(y_after)
    return info


def step_metrics(t, y, r, u=None, power=None) -> dict:
    """Tracking metrics of one run: final values, ISE, IAE, ITAE, control effort and energy.

    ``step_info`` of the response is added when the reference makes a single change.
    """
    t, y, r = (np.asarray(a, dtype=float) for a in (t, y, r))
    e = r - y
    out = {"ISE": ise(t, e), "IAE": iae(t, e), "ITAE": itae(t, e), "final output": float(y[-1]),
           "final reference": float(r[-1])}
    if u is not None:
        out["final input"] = float(np.asarray(u)[-1])
    if power is not None:
        out["Energy"] = energy(t, power)
    jumps = np.nonzero(np.diff(r) != 0)[0]
    if jumps.size == 1:
        k = jumps[0] + 1
        out.update(change_info(t, y, t[k], r[k - 1], r[k]))
    return out

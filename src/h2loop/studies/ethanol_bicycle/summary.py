"""The chain study's ``summary.json``: the ride's headline numbers, the balances, the pure-hydrogen bicycle, the
tunings, the sweep's minimum buffer and worst CO, and the cost of a ride."""

from __future__ import annotations

import numpy as np

__all__ = ["summary"]


def summary(r, quick: bool) -> dict:
    """The study's numbers for ``summary.json`` from its :class:`~.study.Results` ``r``."""
    s = r.stair
    m, b, bike = s.summary, s.balances, r.bicycle
    scale = np.max(np.abs(b["atoms in"]), axis=0)
    fed = _fed_atoms(s.trajectory.columns)
    res = s.residual
    frac = np.abs(res[1:]) / np.maximum(fed[1:], 1e-300)
    best = r.minimum["overall"]
    co = [float(np.nanmax(t["max anode CO [ppm]"])) for t in r.sweep.values()]
    out = {"mode": "quick" if quick else "full", "duration [s]": r.setup.duration,
           "ethanol per km [g/km]": m["ethanol per km [g/km]"],
           "system efficiency [-]": m["system efficiency [-]"], "wheel efficiency [-]": m["wheel efficiency [-]"],
           "minimum buffer volume [L]": None if best is None else best[0],
           "minimum buffer volume at": None if best is None else {"tuning": best[1], "setpoint [bar]": best[2]},
           "worst anode CO [ppm]": max(co), "ride max anode CO [ppm]": m["max anode CO [ppm]"],
           "simulation wall time [s]": s.wall_s, "simulation CPU time [s]": s.cpu_s,
           "pure-hydrogen bicycle wall time [s]": bike.wall_s, "pure-hydrogen bicycle CPU time [s]": bike.cpu_s,
           "ride cost ratio [-]": s.wall_s / bike.wall_s, "ride CPU ratio [-]": s.cpu_s / bike.cpu_s,
           "atom balance closure [-]": dict(zip("CHON", (np.max(np.abs(b["atoms"]), axis=0) / scale).tolist(),
                                                strict=True)),
           "H2 ledger residual [mol]": float(np.max(np.abs(b["H2 ledger"]))),
           "reformer residual [mol]": dict(zip("CHO", res[-1].tolist(), strict=True)),
           "reformer residual peak fraction [-]": dict(zip("CHO", np.max(frac, axis=0).tolist(), strict=True)),
           "pure-hydrogen bicycle": {"distance [m]": bike.distance, "stack energy [J]": bike.energy,
                                     "hydrogen used [mol]": bike.hydrogen, "fuel pressure [bar]": bike.fuel_pressure},
           "chain": {k: v for k, v in m.items() if isinstance(v, float)},
           "tunings": dict(r.tunings), "optimisation": dict(r.optimisation),
           "sweep designs": int(sum(len(t["volume [L]"]) for t in r.sweep.values())),
           "sweep wall time [s]": float(sum(t["wall [s]"] for t in r.sweep.values())),
           "minimum buffer volume per tuning [L]": {k: v["any"] for k, v in r.minimum["per tuning"].items()}}
    if r.flat is not None:
        out["flat"] = {k: v for k, v in r.flat.summary.items() if isinstance(v, float)}
    return out


def _fed_atoms(c) -> np.ndarray:
    """C, H, O atoms fed to the reformer up to each row [mol]."""
    return (np.outer(c["ethanol used [mol]"], [2.0, 6.0, 1.0]) + np.outer(c["water used [mol]"], [0.0, 2.0, 1.0]))

"""``summary.json`` of the garcia2012 study: every result, as plain JSON (the layout of earlier releases).

Keys: ``quick``, ``y0``, ``u0``, ``G``, ``G_10pct``, ``ranking``, ``structures``, ``atom_closure``, ``t2``,
``tuning``, ``optimised``, ``reach``, ``closed``, ``disturbance``, ``optimisation wall time [s]``, ``ops``,
``claims`` and ``wall time [s]`` (added by :meth:`h2loop.studies.Study.reproduce`); structures by number,
set-point tests by gains ("Table 3", "h2loop SIMC", "h2loop optimised") with their "CO change" and
"H2 change".
"""

from __future__ import annotations

import numpy as np

__all__ = ["summary"]


def _change(c) -> dict:
    return {"settling [s]": c.settling, "overshoot [%]": c.overshoot, "moves [%]": dict(c.moves),
            "saturated": dict(c.saturated), "final error [%]": c.final_error, "change [%]": c.change}


def _test(t, gains: bool = True) -> dict:
    out = {"gains": list(t.gains)} if gains else {}
    return out | {"CO change": _change(t.co), "H2 change": _change(t.h2)}


def _reach(r) -> dict:
    return {"structure": r.structure, "inputs": r.inputs, "d_H2 [%]": r.d_h2, "d_CO [%]": r.d_co,
            "converged": r.converged, "moves [%]": None if r.moves is None else list(r.moves),
            "linear moves [%]": None if r.linear_moves is None else list(r.linear_moves),
            "within_limits": r.within_limits, "limits [%]": [list(r.limits[0]), list(r.limits[1])]}


def _tuning(tn) -> dict:
    out = {}
    for k, lp in enumerate(tn.loops, 1):
        out[f"loop{k}"] = {"input": lp.input, "output": lp.output,
                           "fopdt": {"tangent": str(lp.tangent), "least_squares": str(lp.least_squares)},
                           "zn": None if lp.zn is None else lp.zn.as_dict(),
                           "simc": None if lp.simc is None else lp.simc.as_dict()}
    return out


def _optimised(res) -> dict:
    out = {}
    for s, o in res.optimised.items():
        out[s] = {"gains": list(o.gains), "SIMC gains": list(o.simc_gains), "cost SIMC": o.cost_simc,
                  "cost": o.cost, "evaluations": o.evaluations, "wall [s]": o.wall_s + res.tests.optimised_wall_s[s],
                  "setpoint test": _test(res.closed[s].optimised)}
    return out


def summary(res, claims) -> dict:
    """The summary of :class:`~.results.Results` ``res`` with its ``claims`` (the study adds its wall time)."""
    c, t = res.controllability, res.tests
    return _plain({
        "quick": res.setup.quick, "y0": res.y0, "u0": res.u0, "G": c.G, "G_10pct": c.G_10pct,
        "ranking": list(c.ranking),
        "structures": {s: {"lambda11": v.lambda11, "CN": v.cn, "MRI": v.mri} for s, v in c.structures.items()},
        "atom_closure": c.atom_closure, "t2": res.t2,
        "tuning": {s: _tuning(tn) for s, tn in res.tuning.items()},
        "optimised": _optimised(res),
        "reach": {s: {"published": _reach(r.published), "CO only": _reach(r.co_only), "10 %/10 %": _reach(r.ten_ten)}
                  for s, r in res.reach.items()},
        "closed": {s: {label: _test(x) for label, x in tests.by_label().items()} for s, tests in t.closed.items()},
        "disturbance": {s: {n: {"peak F_H2 [%]": v.peak_h2, "peak F_CO [%]": v.peak_co, "end F_H2 [%]": v.end_h2,
                                "end F_CO [%]": v.end_co} for n, v in d.items()} for s, d in t.disturbance.items()},
        "optimisation wall time [s]": res.optimisation_wall_s,
        "ops": {k: _test(v, gains=k == "nominal") for k, v in t.ops.items()},
        "claims": [list(x) for x in claims],
    })


def _plain(v):
    """JSON-ready: dict keys as strings, arrays and tuples as lists, NumPy scalars as Python numbers."""
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v

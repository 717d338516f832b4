"""The values of the hybrid study that the reference numbers of docs/studies/hybrid_bicycle.md §3 compare with:
the stack-only baseline by route and stack size, and single designs of the sweeps (energy manager, route, stack
cells, battery capacity)."""

from __future__ import annotations

from ..published import NotComputed
from .analysis import CAP, CELLS, M

__all__ = ["values", "CAUSES"]

CAUSES = {
    "estimate": "the reference number is a quasi-static hand estimate from segment means (docs/studies/"
                "hybrid_bicycle.md §3), not a test value",
    "by time": "the reference stack-only speeds are those of the 120 s time staircase; the study rides the "
               "same grades by distance",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`)."""
_BASE = ("hydrogen [g/km]", "min speed after 200 m [m/s]")
_DESIGN = ("hydrogen [g/km]", "SOC-corrected hydrogen [g/km]")


def values(res, published) -> dict:
    """The values the published numbers name (:class:`~.study.Results` ``res``): every one found among the
    study's baselines and designs, the others :class:`NotComputed` (not in the reduced run's grid)."""
    out = {}
    for route, base in res.baselines.items():
        out |= {(f"baseline {route}", f"{m}, k = {k:g}"): v[m] for k, v in base.items() for m in _BASE}
    ok = res.designs[res.designs["status"] == "ok"]
    for p in published:
        if (p.case, p.metric) in out:
            continue
        if p.case.startswith("baseline"):
            out[(p.case, p.metric)] = None
            continue
        ems, route = p.case.split(" ")
        metric, k, q = p.metric.split(", ")
        k, q = float(k.removeprefix("k = ")), float(q.removesuffix(" Ah"))
        d = ok[(ok["route"] == route) & (ok["ems"] == ems) & (ok[CELLS] == k) & (ok[CAP] == q)]
        out[(p.case, p.metric)] = float(d.iloc[0][M(metric)]) if len(d) else None
    why = NotComputed("not among the designs run" + (" in the reduced mode" if res.quick else ""), "not run")
    return {key: why if v is None else v for key, v in out.items()}

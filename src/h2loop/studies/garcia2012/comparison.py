"""The values of h2loop's runs that the published numbers of García et al. (2012) compare with.

:func:`values` computes, by ``(case, metric)``, every value that ``studies/data/garcia2012_published.toml``
names (a structure left out of the reduced run is :class:`~h2loop.studies.published.NotComputed`, with the
reason); :func:`rows` pairs them with the published numbers, adds what the run found about each row (whether
the structure reaches its targets on this model, an input at its limit, a test that never settled) and
h2loop's own rows of Table 1's controllability indices.
"""

from __future__ import annotations

import dataclasses
import math

from ...systems import reformer as ref
from ..comparison import Row
from ..published import NotComputed, compare
from .reachability import status

__all__ = ["values", "rows", "CAUSES", "DOC"]

CAUSES = {
    "wgs": "CO follows the water-gas-shift equilibrium on this model (gain 2.4 to ethanol; "
           "docs/studies/garcia2012.md §5)",
    "garbled": "the paper's text for them is garbled (docs/studies/garcia2012.md §3)",
    "bound": "the paper gives a bound ('more than 2000 s'), not a value",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`)."""
DOC = "docs/studies/garcia2012.md"
MOVES = {2: ("F_E", "T_F2"), 3: ("F_W", "T_F2"), 4: ("T_in", "T_F2"), 5: ("T_F1", "T_F2")}
"""The inputs whose moves the paper gives for structures 2-5 (those of Table 1)."""


def _not_run(s: int) -> NotComputed:
    return NotComputed(f"structure {s} is not run in quick mode", "not run")


def values(res) -> dict:
    """Every value the published numbers name, by ``(case, metric)`` (:class:`~.results.Results` ``res``)."""
    out = {("nominal", "F_H2 [mol/s]"): float(res.y0[0]), ("nominal", "F_CO [mol/s]"): float(res.y0[1]),
           ("step F_E +10 %", "t2% of F_H2 [s]"): res.t2}
    for s in ref.STRUCTURES:
        test = res.closed[s].table3 if s in res.closed else None
        out[(f"setpoint S{s}", "settling, Table 3 gains [s]")] = _not_run(s) if test is None else test.settling
        for n in ref.STRUCTURES[s]:
            out[(f"setpoint S{s}", f"{n} move, Table 3 gains [%]")] = _not_run(s) if test is None else test.h2.moves[n]
    for s in (2, 5):
        for k in (1, 2):
            zn = res.tuning[s].loops[k - 1].zn if s in res.tuning else None
            for g in ("Kp", "Ki"):
                metric = (f"tuning S{s}", f"ZN {g}, loop {k}")
                if s not in res.tuning:
                    out[metric] = _not_run(s)
                elif zn is None:
                    out[metric] = NotComputed("the tangent FOPDT fit of the +1 % step failed")
                else:
                    out[metric] = getattr(zn, g.lower())
    return out


def _run_notes(res) -> dict[str, tuple[str, str | None]]:
    """What the run found about some rows: published key → (note, cause or None for the published one)."""
    out = {}
    s2 = res.closed[2].table3.settling if 2 in res.closed else None
    if s2 is not None and math.isnan(s2):
        out["s2_settling"] = ("did not settle within the run", None)
    for s, names in MOVES.items():
        reach = res.reach[s].published
        for n in names:
            key = f"s{s}_move_{n.replace('_', '')}"
            note = status(reach)
            if s in res.closed and res.closed[s].table3.h2.saturated[n]:
                note = "at its limit; " + note
            cause = "unreachable" if not reach.within_limits else "garbled" if s == 2 else ""
            out[key] = (note, cause)
    return out


def _structure_rows(res) -> list[Row]:
    """h2loop's own rows: Table 1's λ11, CN and MRI of each structure (no published number)."""
    out = []
    for s, v in res.controllability.structures.items():
        out.append(Row(f"structure {s}: RGA lambda11 / CN / MRI (scaled, h = 0.01)", "-", None, v.cn, "Table 1",
                       f"lambda11 = {v.lambda11:.3f}, CN = {v.cn:.3g}, MRI = {v.mri:.3g}; the model's reference "
                       f"values: {DOC} §2"))
    return out


def rows(published, res) -> list[Row]:
    """Every published number beside its value, then h2loop's own rows.

    A row's note is the paper's wording, h2loop's comment and what the run found (``"not computed: <reason>"``
    first when there is no value); its cause is the published one unless the run says otherwise (a reachable
    target has none; a structure not run is "not run").
    """
    vals, found = values(res), _run_notes(res)
    out = []
    for p, row in zip(published, compare(published, vals), strict=True):
        v = vals.get((p.case, p.metric))
        note, cause = found.get(p.key, ("", None))
        text = "; ".join(x for x in (p.note, p.comment, note) if x)
        if isinstance(v, NotComputed):
            text = f"not computed: {v.reason}" + (f"; {text}" if text else "")
            cause = v.cause or cause
        out.append(dataclasses.replace(row, note=text, cause=p.cause if cause is None else cause))
    return out + _structure_rows(res)

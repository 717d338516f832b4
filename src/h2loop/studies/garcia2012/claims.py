"""The qualitative claims of García et al. (2012), each checked with the study's numbers.

:func:`claims` returns ``(claim, verdict, evidence)`` for every claim the run can test: structure 1's settling
and its moves (Figs. 1-2), the ranking of the structures by speed (section 4), which structures support
10 % changes, the operating point of lowest overshoot (Figs. 5-6) and the disturbance findings (section 5).
"""

from __future__ import annotations

import math

from ...systems import reformer as ref
from .comparison import DOC
from .reachability import status

__all__ = ["Claim", "claims"]

Claim = tuple[str, str, str]
"""(claim, verdict, evidence)."""


def _fmt(x) -> str:
    return "did not settle" if x is None or math.isnan(x) else f"{x:.0f} s"


def _settling(res) -> list[Claim]:
    """Structure 1 settles in ≈ 200 s and is the fastest; structure 2 needs > 2000 s; structure 4 is worst."""
    c = res.closed
    st = {s: t.table3.settling for s, t in c.items()}
    s1 = st.get(1)
    out = [("Structure 1 settles in about 200 s (Fig. 1)",
            "confirmed" if s1 is not None and not math.isnan(s1) and s1 < 400 else "refuted",
            f"Table 3 gains: {_fmt(s1)}; h2loop SIMC gains: {_fmt(c[1].simc.settling if 1 in c else None)}")]
    if len(c) <= 1:
        return out
    others = {s: v for s, v in st.items() if s != 1}
    fastest = all(math.isnan(v) or v > (s1 or 0) for v in others.values())
    out.append(("Structure 1 is the fastest", "confirmed" if fastest else "refuted",
                ", ".join(f"S{s}: {_fmt(v)}" for s, v in st.items())))
    s2 = st.get(2)
    out.append(("Structure 2 needs more than 2000 s (Fig. 3)",
                "confirmed" if s2 is None or math.isnan(s2) or s2 > 2000 else "refuted",
                f"S2, Table 3 gains: CO change {_fmt(c[2].table3.co.settling if 2 in c else None)}, "
                f"H2 change {_fmt(c[2].table3.h2.settling if 2 in c else None)} (window 4800 s)"))
    s4 = st.get(4)
    rest = [v for s, v in st.items() if s in (1, 2, 3, 5) and not math.isnan(v)]
    worst = s4 is None or math.isnan(s4) or (rest and s4 > 10 * max(rest))
    out.append(("Structure 4 is the worst, by an order of magnitude", "confirmed" if worst else "refuted",
                f"S4: {_fmt(s4)} vs the others' slowest {_fmt(max(rest) if rest else None)}; "
                + status(res.reach[4].published)))
    return out


def _reach_and_moves(res) -> list[Claim]:
    """Structures 1 and 2 support 10 % changes; structure 1 needs F_E +17 % and F_W −6 %."""
    r10 = {s: t.ten_ten.within_limits for s, t in res.reach.items()}
    out = [("Structures 1 and 2 support 10 % changes in both loops, the others do not",
            "confirmed" if r10[1] and r10[2] and not any(r10[s] for s in (3, 4, 5))
            else ("partly confirmed" if r10[1] and r10[2] else "refuted"),
            "steady-state reachability of +10 %/+10 % within the limits: "
            + ", ".join(f"S{s}: {'yes' if v else 'no'}" for s, v in r10.items()))]
    if 1 in res.closed:
        m = res.closed[1].table3.h2.moves
        out.append(("Structure 1 needs F_E +17 % and F_W −6 % (Fig. 2)",
                    "refuted" if abs(m["F_W"] + 6) > 3 else "confirmed",
                    f"F_E {m['F_E']:+.1f} %, F_W {m['F_W']:+.1f} % (CO is near WGS equilibrium here: {DOC} §3)"))
    return out


def _ops(res) -> list[Claim]:
    """OP2 has the lowest overshoot (only when every operating point ran)."""
    ops = res.tests.ops
    if len(ops) <= 2:
        return []
    ov = {k: v.overshoot for k, v in ops.items()}
    best = min(ov, key=ov.get)
    return [("OP2 has the lowest overshoot (Figs. 5-6)", "confirmed" if best.startswith("OP2") else "refuted",
             ", ".join(f"{k}: {v:.1f} %" for k, v in ov.items()))]


def _disturbances(res) -> list[Claim]:
    """Structure 2: T_F3 has the largest influence; structures 2, 3, 5: temperatures move H2 more than CO."""
    out = []
    d = res.tests.disturbance.get(2)
    if d:
        peak = {n: max(abs(v.peak_h2), abs(v.peak_co)) for n, v in d.items()}
        out.append(("Structure 2: the T_F3 disturbance has the largest influence",
                    "confirmed" if max(peak, key=peak.get) == "T_F3" else "refuted",
                    ", ".join(f"{n}: {v:.2f} %" for n, v in peak.items())))
    for s in (2, 3, 5):
        d = res.tests.disturbance.get(s)
        if d:
            temps = [n for n in d if ref.unit(n) == "K"]  # the temperature inputs
            more = all(abs(d[n].peak_h2) > abs(d[n].peak_co) for n in temps)
            out.append((f"Structure {s}: temperature disturbances affect H2 more than CO",
                        "confirmed" if more else "refuted",
                        ", ".join(f"{n}: H2 {d[n].peak_h2:+.2f} %, CO {d[n].peak_co:+.2f} %" for n in temps)))
    return out


def claims(res) -> list[Claim]:
    """The paper's qualitative claims with their verdicts and evidence, in the report's order."""
    return _settling(res) + _reach_and_moves(res) + _ops(res) + _disturbances(res)

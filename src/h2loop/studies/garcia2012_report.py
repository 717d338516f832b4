"""comparison.csv rows and the qualitative claims of the garcia2012 study (report.md: garcia2012_markdown)."""

from __future__ import annotations

import math

from ..systems import reformer as ref
from .comparison import Row

__all__ = ["rows", "claims", "CAUSES"]

CAUSES = {
    "wgs": "CO follows the water-gas-shift equilibrium on this model (gain 2.4 to ethanol; "
           "docs/studies/garcia2012.md §5)",
    "garbled": "the paper's text for them is garbled (docs/studies/garcia2012.md §3)",
    "bound": "the paper gives a bound ('more than 2000 s'), not a value",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`)."""
_DOC = "docs/studies/garcia2012.md"


def _get(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def _settle(m):
    """Settling of a run: the longer of its two set-point changes (nan if one never settled)."""
    if m is None:
        return None
    a, b = m["CO change"]["settling [s]"], m["H2 change"]["settling [s]"]
    return float("nan") if (math.isnan(a) or math.isnan(b)) else max(a, b)


def _moves(names, moves):
    return ", ".join(f"{n} {m:+.1f} %" for n, m in zip(names, moves, strict=True))


def _status(res, s):
    r = res["reach"][s]["published"]
    lim = ", ".join(f"[{lo:+.0f}, {hi:+.0f}] %" for lo, hi in zip(*r["limits [%]"], strict=True))
    if r["within_limits"]:
        return "reachable"
    lin = r["linear moves [%]"]
    if not r["converged"]:
        return (
            "not reachable: no steady state of this model meets both targets with these two inputs "
            f"in the physical range (small-signal estimate {_moves(r['inputs'], lin)}; limits {lim})"
        )
    return f"not reachable: needs {_moves(r['inputs'], r['moves [%]'])} (limits {lim})"


def _structure_rows(add, res, closed) -> None:
    """The rows of structures 2-5 (settling, input moves) and Table 3's Z-N gains, through ``add``."""
    quick_note = "not run in quick mode"
    s2 = _settle(_get(closed, 2, "Table 3"))
    unsettled = s2 is not None and math.isnan(s2)
    add("s2_settling", s2, quick_note if 2 not in closed else "did not settle within the run" if unsettled else "",
        "bound" if 2 in closed else "")
    for s, keys in (
        (2, (("s2_move_FE", "F_E"), ("s2_move_TF2", "T_F2"))),
        (3, (("s3_move_FW", "F_W"), ("s3_move_TF2", "T_F2"))),
        (4, (("s4_move_Tin", "T_in"), ("s4_move_TF2", "T_F2"))),
        (5, (("s5_move_TF1", "T_F1"), ("s5_move_TF2", "T_F2"))),
    ):
        for key, n in keys:
            note = _status(res, s)
            sat = _get(closed, s, "Table 3", "H2 change", "saturated", n)
            reachable = res["reach"][s]["published"]["within_limits"]
            add(
                key,
                _get(closed, s, "Table 3", "H2 change", "moves [%]", n),
                (quick_note + "; " if s not in closed else ("at its limit; " if sat else "")) + note,
                "" if s not in closed else ("unreachable" if not reachable else "garbled" if s == 2 else ""),
            )
    for s in (2, 5):
        for k, (gk, attr) in enumerate((("kp1", "kp"), ("ki1", "ki"), ("kp2", "kp"), ("ki2", "ki"))):
            zn = _get(res["tuning"], s, f"loop{1 + k // 2}", "zn")
            add(
                f"s{s}_zn_{gk}",
                None if zn is None else getattr(zn, attr),
                "h2loop ZN reaction curve (tangent FOPDT of a simulated +1 % step)"
                if zn is not None
                else quick_note,
                "tuning" if zn is not None else "",
            )


def rows(res, pub) -> list[Row]:
    """Published numbers next to h2loop's (``published`` from ``garcia2012_published.toml``)."""
    out = []

    def add(key, value, note="", cause=""):
        p = pub[key]
        value = None if value is None else float(value)
        out.append(
            Row(
                p["quantity"],
                p["unit"],
                p["value"],
                value,
                p["source"],
                "; ".join(x for x in (p.get("note", ""), note) if x),
                "not run" if value is None and not cause else cause,
            )
        )

    add("F_H2_nominal", res["y0"][0], "steady state by node marching")
    add("F_CO_nominal", res["y0"][1], "steady state by node marching")
    add("pure_delay", res["t2"], "t2% from 1 s samples, final value = new steady state")
    closed = res["closed"]
    add(
        "s1_settling",
        _settle(_get(closed, 1, "Table 3")),
        "both outputs within 2 % of the change, Table 3 gains",
    )
    for key, n in (("s1_move_FE", "F_E"), ("s1_move_FW", "F_W")):
        add(
            key,
            _get(closed, 1, "Table 3", "H2 change", "moves [%]", n),
            f"final move after both changes; CO follows the water-gas-shift equilibrium here (gain 2.4 to "
            f"F_E; {_DOC} §3)",
            "wgs",
        )
    _structure_rows(add, res, closed)
    for s, v in res["structures"].items():
        out.append(
            Row(
                f"structure {s}: RGA lambda11 / CN / MRI (scaled, h = 0.01)",
                "-",
                None,
                v["CN"],
                "Table 1",
                f"lambda11 = {v['lambda11']:.3f}, CN = {v['CN']:.3g}, MRI = {v['MRI']:.3g}; the model's reference "
                f"values: {_DOC} §2",
            )
        )
    return out


def claims(res) -> list[tuple[str, str, str]]:
    """The paper's qualitative claims: (claim, verdict, evidence)."""
    c = res["closed"]
    st = {s: _settle(_get(c, s, "Table 3")) for s in c}
    tu = {s: _settle(_get(c, s, "h2loop SIMC")) for s in c}
    out = []

    def fmt(x):
        return "did not settle" if x is None or math.isnan(x) else f"{x:.0f} s"

    s1 = st.get(1)
    out.append(
        (
            "Structure 1 settles in about 200 s (Fig. 1)",
            "confirmed" if s1 is not None and not math.isnan(s1) and s1 < 400 else "refuted",
            f"Table 3 gains: {fmt(s1)}; h2loop SIMC gains: {fmt(tu.get(1))}",
        )
    )
    if len(c) > 1:
        others = {s: v for s, v in st.items() if s != 1}
        fastest = all(math.isnan(v) or v > (s1 or 0) for v in others.values())
        out.append(
            (
                "Structure 1 is the fastest",
                "confirmed" if fastest else "refuted",
                ", ".join(f"S{s}: {fmt(v)}" for s, v in st.items()),
            )
        )
        s2 = st.get(2)
        out.append(
            (
                "Structure 2 needs more than 2000 s (Fig. 3)",
                "confirmed" if s2 is None or math.isnan(s2) or s2 > 2000 else "refuted",
                f"S2, Table 3 gains: CO change {fmt(_get(c, 2, 'Table 3', 'CO change', 'settling [s]'))}, "
                f"H2 change {fmt(_get(c, 2, 'Table 3', 'H2 change', 'settling [s]'))} (window 4800 s)",
            )
        )
        s4 = st.get(4)
        rest = [v for s, v in st.items() if s in (1, 2, 3, 5) and not math.isnan(v)]
        worst = s4 is None or math.isnan(s4) or (rest and s4 > 10 * max(rest))
        out.append(
            (
                "Structure 4 is the worst, by an order of magnitude",
                "confirmed" if worst else "refuted",
                f"S4: {fmt(s4)} vs the others' slowest {fmt(max(rest) if rest else None)}; "
                + _status(res, 4),
            )
        )
    r10 = {s: res["reach"][s]["10 %/10 %"]["within_limits"] for s in res["reach"]}
    out.append(
        (
            "Structures 1 and 2 support 10 % changes in both loops, the others do not",
            "confirmed"
            if r10[1] and r10[2] and not any(r10[s] for s in (3, 4, 5))
            else ("partly confirmed" if r10[1] and r10[2] else "refuted"),
            "steady-state reachability of +10 %/+10 % within the limits: "
            + ", ".join(f"S{s}: {'yes' if v else 'no'}" for s, v in r10.items()),
        )
    )
    m = _get(c, 1, "Table 3", "H2 change", "moves [%]")
    if m:
        out.append(
            (
                "Structure 1 needs F_E +17 % and F_W −6 % (Fig. 2)",
                "refuted" if abs(m["F_W"] + 6) > 3 else "confirmed",
                f"F_E {m['F_E']:+.1f} %, F_W {m['F_W']:+.1f} % (CO is near WGS equilibrium here: {_DOC} §3)",
            )
        )
    ops = res.get("ops", {})
    if len(ops) > 2:
        ov = {
            k: max(v["CO change"]["overshoot [%]"], v["H2 change"]["overshoot [%]"]) for k, v in ops.items()
        }
        best = min(ov, key=ov.get)
        out.append(
            (
                "OP2 has the lowest overshoot (Figs. 5-6)",
                "confirmed" if best.startswith("OP2") else "refuted",
                ", ".join(f"{k}: {v:.1f} %" for k, v in ov.items()),
            )
        )
    d = res["disturbance"].get(2)
    if d:
        peak = {n: max(abs(v["peak F_H2 [%]"]), abs(v["peak F_CO [%]"])) for n, v in d.items()}
        out.append(
            (
                "Structure 2: the T_F3 disturbance has the largest influence",
                "confirmed" if max(peak, key=peak.get) == "T_F3" else "refuted",
                ", ".join(f"{n}: {v:.2f} %" for n, v in peak.items()),
            )
        )
    for s in (2, 3, 5):
        d = res["disturbance"].get(s)
        if d:
            temps = [n for n in d if ref.unit(n) == "K"]  # the temperature inputs
            more = all(abs(d[n]["peak F_H2 [%]"]) > abs(d[n]["peak F_CO [%]"]) for n in temps)
            out.append(
                (
                    f"Structure {s}: temperature disturbances affect H2 more than CO",
                    "confirmed" if more else "refuted",
                    ", ".join(
                        f"{n}: H2 {d[n]['peak F_H2 [%]']:+.2f} %, CO {d[n]['peak F_CO [%]']:+.2f} %"
                        for n in temps
                    ),
                )
            )
    return out

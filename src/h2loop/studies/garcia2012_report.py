"""comparison.csv rows, the qualitative claims and report.md of the garcia2012 study."""

from __future__ import annotations

import math

from ..systems import reformer as ref
from .comparison import Row

__all__ = ["rows", "claims", "report_text"]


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
        return ("not reachable: no steady state of this model meets both targets with these two inputs "
                f"in the physical range (small-signal estimate {_moves(r['inputs'], lin)}; limits {lim})")
    return f"not reachable: needs {_moves(r['inputs'], r['moves [%]'])} (limits {lim})"


def rows(res, pub) -> list[Row]:
    """Published numbers next to h2loop's (``published`` from ``garcia2012_published.toml``)."""
    out = []

    def add(key, value, note=""):
        p = pub[key]
        out.append(Row(p["quantity"], p["unit"], p["value"], None if value is None else float(value),
                       p["source"], "; ".join(x for x in (p.get("note", ""), note) if x)))

    add("F_H2_nominal", res["y0"][0], "steady state by node marching")
    add("F_CO_nominal", res["y0"][1], "steady state by node marching")
    add("pure_delay", res["t2"], "t2% from 1 s samples, final value = new steady state")
    closed = res["closed"]
    add("s1_settling", _settle(_get(closed, 1, "Table 3")), "both outputs within 2 % of the change, Table 3 gains")
    for key, n in (("s1_move_FE", "F_E"), ("s1_move_FW", "F_W")):
        add(key, _get(closed, 1, "Table 3", "H2 change", "moves [%]", n),
            "final move after both changes; spec §11: CO follows WGS equilibrium here (gain 2.4 to F_E)")
    quick_note = "not run in quick mode"
    add("s2_settling", _settle(_get(closed, 2, "Table 3")), "" if 2 in closed else quick_note)
    for s, keys in ((2, (("s2_move_FE", "F_E"), ("s2_move_TF2", "T_F2"))),
                    (3, (("s3_move_FW", "F_W"), ("s3_move_TF2", "T_F2"))),
                    (4, (("s4_move_Tin", "T_in"), ("s4_move_TF2", "T_F2"))),
                    (5, (("s5_move_TF1", "T_F1"), ("s5_move_TF2", "T_F2")))):
        for key, n in keys:
            note = _status(res, s)
            sat = _get(closed, s, "Table 3", "H2 change", "saturated", n)
            add(key, _get(closed, s, "Table 3", "H2 change", "moves [%]", n),
                (quick_note + "; " if s not in closed else ("at its limit; " if sat else "")) + note)
    for s in (2, 5):
        for k, (gk, attr) in enumerate((("kp1", "kp"), ("ki1", "ki"), ("kp2", "kp"), ("ki2", "ki"))):
            zn = _get(res["tuning"], s, f"loop{1 + k // 2}", "zn")
            add(f"s{s}_zn_{gk}", None if zn is None else getattr(zn, attr),
                "h2loop ZN reaction curve (tangent FOPDT of a simulated +1 % step)" if zn is not None
                else quick_note)
    for s, v in res["structures"].items():
        out.append(Row(f"structure {s}: RGA lambda11 / CN / MRI (scaled, h = 0.01)", "-", None, v["CN"],
                       "spec §11", f"lambda11 = {v['lambda11']:.3f}, CN = {v['CN']:.3g}, MRI = {v['MRI']:.3g}"))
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
    out.append(("Structure 1 settles in about 200 s (Fig. 1)",
                "confirmed" if s1 is not None and not math.isnan(s1) and s1 < 400 else "refuted",
                f"Table 3 gains: {fmt(s1)}; h2loop SIMC gains: {fmt(tu.get(1))}"))
    if len(c) > 1:
        others = {s: v for s, v in st.items() if s != 1}
        fastest = all(math.isnan(v) or v > (s1 or 0) for v in others.values())
        out.append(("Structure 1 is the fastest", "confirmed" if fastest else "refuted",
                    ", ".join(f"S{s}: {fmt(v)}" for s, v in st.items())))
        s2 = st.get(2)
        out.append(("Structure 2 needs more than 2000 s (Fig. 3)",
                    "confirmed" if s2 is None or math.isnan(s2) or s2 > 2000 else "refuted", f"S2: {fmt(s2)}"))
        s4 = st.get(4)
        rest = [v for s, v in st.items() if s in (1, 2, 3, 5) and not math.isnan(v)]
        worst = s4 is None or math.isnan(s4) or (rest and s4 > 10 * max(rest))
        out.append(("Structure 4 is the worst, by an order of magnitude", "confirmed" if worst else "refuted",
                    f"S4: {fmt(s4)} vs the others' slowest {fmt(max(rest) if rest else None)}; "
                    + _status(res, 4)))
    r10 = {s: res["reach"][s]["10 %/10 %"]["within_limits"] for s in res["reach"]}
    out.append(("Structures 1 and 2 support 10 % changes in both loops, the others do not",
                "confirmed" if r10[1] and r10[2] and not any(r10[s] for s in (3, 4, 5)) else
                ("partly confirmed" if r10[1] and r10[2] else "refuted"),
                "steady-state reachability of +10 %/+10 % within the limits: "
                + ", ".join(f"S{s}: {'yes' if v else 'no'}" for s, v in r10.items())))
    m = _get(c, 1, "Table 3", "H2 change", "moves [%]")
    if m:
        out.append(("Structure 1 needs F_E +17 % and F_W −6 % (Fig. 2)",
                    "refuted" if abs(m["F_W"] + 6) > 3 else "confirmed",
                    f"F_E {m['F_E']:+.1f} %, F_W {m['F_W']:+.1f} % (spec §11: CO is near WGS equilibrium here)"))
    ops = res.get("ops", {})
    if len(ops) > 2:
        ov = {k: max(v["CO change"]["overshoot [%]"], v["H2 change"]["overshoot [%]"]) for k, v in ops.items()}
        best = min(ov, key=ov.get)
        out.append(("OP2 has the lowest overshoot (Figs. 5-6)", "confirmed" if best.startswith("OP2") else
                    "refuted", ", ".join(f"{k}: {v:.1f} %" for k, v in ov.items())))
    d = res["disturbance"].get(2)
    if d:
        peak = {n: max(abs(v["peak F_H2 [%]"]), abs(v["peak F_CO [%]"])) for n, v in d.items()}
        out.append(("Structure 2: the T_F3 disturbance has the largest influence",
                    "confirmed" if max(peak, key=peak.get) == "T_F3" else "refuted",
                    ", ".join(f"{n}: {v:.2f} %" for n, v in peak.items())))
    for s in (2, 3, 5):
        d = res["disturbance"].get(s)
        if d:
            temps = [n for n in d if n.startswith("T")]
            more = all(abs(d[n]["peak F_H2 [%]"]) > abs(d[n]["peak F_CO [%]"]) for n in temps)
            out.append((f"Structure {s}: temperature disturbances affect H2 more than CO",
                        "confirmed" if more else "refuted",
                        ", ".join(f"{n}: H2 {d[n]['peak F_H2 [%]']:+.2f} %, CO {d[n]['peak F_CO [%]']:+.2f} %"
                                  for n in temps)))
    return out


def _f(x, spec=".3g"):
    if x is None:
        return "–"
    if isinstance(x, float) and math.isnan(x):
        return "not settled"
    return format(x, spec)


def report_text(res, comparison_md: str, figure_names) -> str:
    """report.md of the study."""
    L = ["# garcia2012: decentralised PI control of an ethanol steam reformer", "",
         "García, Serra, Llorca, Riera (2012), *Design of linear controllers applied to an ethanol steam "
         "reformer for PEM fuel cell applications*, reproduced on the model of the reference specification "
         "(`reformer.md`; parameter set `garcia2012`, 15 nodes per stage, 285 states). The paper's own model "
         "constants are not public: the specification is calibrated to Table 2, the 11 s delay and the H2 "
         "optimum in T_F,S2, so closed-loop numbers are this model's, not García's."
         + (" **Quick mode**: structure 1 only, short horizons." if res["quick"] else ""), "",
         "## Published versus reproduced", "", comparison_md,
         "## Nominal point and dynamics", "",
         f"- outlet F_H2 = {res['y0'][0]:.6g} mol/s, F_CO = {res['y0'][1]:.6g} mol/s (Table 2: 6.39e-3, "
         "1.34e-4);",
         f"- C, H, O atom balances closed to {res['atom_closure']:.1e} relative;",
         f"- pure delay (t2% of F_H2 after a +10 % F_E step): {res['t2']:.2f} s (paper: ≈ 11 s).", "",
         "## Controllability: all 30 pairings (scaled gains, central differences h = 0.01)", "",
         "Gain matrix (rows F_H2, F_CO; columns F_E, F_W, T_in, T_F1, T_F2, T_F3):", "",
         "| | " + " | ".join(("F_E", "F_W", "T_in", "T_F1", "T_F2", "T_F3")) + " |", "|---" * 7 + "|"]
    for name, row in zip(("F_H2", "F_CO"), res["G"], strict=True):
        L.append(f"| {name} | " + " | ".join(f"{v:.4f}" for v in row) + " |")
    L += ["", "| rank | pairing (H2, CO) | λ11 | RGA number | NI | CN | MRI | viable | Table 1 |",
          "|---|---|---|---|---|---|---|---|---|"]
    table1 = {v: k for k, v in ref.STRUCTURES.items()}
    for r in res["ranking"]:
        s = table1.get(tuple(r["inputs"]), "")
        L.append(f"| {r['rank']} | {r['inputs'][0]}→H2, {r['inputs'][1]}→CO | {r['lambda11']:.3f} | "
                 f"{r['rga_number']:.3g} | {r['niederlinski']:.3g} | {r['condition_number']:.3g} | "
                 f"{r['mri']:.3g} | {'yes' if r['viable'] else 'no'} | {s} |")
    L += ["", "## Tuning (FOPDT of simulated +1 % steps; gains in absolute SI units, parallel form)", "",
          "ZN: Ziegler-Nichols reaction curve (tangent fit), as the paper's Z-N rows. SIMC: Skogestad's rule on the "
          "least-squares FOPDT with τc = max(2L, T/3); these are the 'h2loop SIMC' gains of the closed loops "
          "(signs from the gain matrix).", "",
          "| structure | loop | K | L [s] | T [s] (least squares) | ZN Kp | ZN Ki | SIMC Kp | SIMC Ki | Table 3 Kp | "
          "Table 3 Ki |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s, tn in res["tuning"].items():
        pub = res["closed"].get(s, {}).get("Table 3", {}).get("gains")
        for k in (1, 2):
            lp = tn[f"loop{k}"]
            fo = lp["fopdt"]["least_squares"]
            zn, sm = lp["zn"], lp["simc"]
            fk = (f"{fo.gain:.3g} | {fo.dead_time:.1f} | {fo.time_constant:.1f}" if not isinstance(fo, str)
                  else "fit failed | | ")
            L.append(f"| {s} | {lp['input']}→{lp['output']} | {fk} | {_f(zn and zn.kp)} | {_f(zn and zn.ki)} | "
                     f"{_f(sm and sm.kp)} | {_f(sm and sm.ki)} | {_f(pub and pub[2 * k - 2])} | "
                     f"{_f(pub and pub[2 * k - 1])} |")
    L += ["", "## Set-point tracking (published scenarios)", "",
          "Settling: both outputs within 2 % of the change (relative to the references) for good; overshoot in % "
          "of the change; moves in % of nominal at the end of each window ('lim': at the actuator limit).", "",
          "| structure | gains | Kp1, Ki1, Kp2, Ki2 | CO change: settling | overshoot | H2 change: settling | "
          "overshoot | final moves | status |", "|---|---|---|---|---|---|---|---|---|"]
    for s, byg in res["closed"].items():
        for label, m in byg.items():
            mv = ", ".join(f"{n} {v:+.1f} %{' lim' if m['H2 change']['saturated'][n] else ''}"
                           for n, v in m["H2 change"]["moves [%]"].items())
            g = ", ".join(f"{x:.3g}" for x in m["gains"])
            L.append(f"| {s} | {label} | {g} | {_f(m['CO change']['settling [s]'], '.0f')} | "
                     f"{m['CO change']['overshoot [%]']:.1f} % | {_f(m['H2 change']['settling [s]'], '.0f')} | "
                     f"{m['H2 change']['overshoot [%]']:.1f} % | {mv} | {_status(res, s)} |")
    L += ["", "## Reachability on this model (steady state, actuator limits of spec §15)", "",
          "| structure | target (H2, CO) | inputs | steady moves needed | small-signal estimate | within limits |",
          "|---|---|---|---|---|---|"]
    for s, rr in res["reach"].items():
        for label, r in rr.items():
            mv = ", ".join(f"{m:+.2f} %" for m in r["moves [%]"]) if r["converged"] else "no steady solution"
            lin = ", ".join(f"{m:+.1f} %" for m in r["linear moves [%]"])
            L.append(f"| {s} | {label}: {r['d_H2 [%]']:+.0f} %, {r['d_CO [%]']:+.0f} % | {', '.join(r['inputs'])} | "
                     f"{mv} | {lin} | {'yes' if r['within_limits'] else 'no'} |")
    L += ["", "Structures 4 and 5 pair F_H2 with inputs of tiny, *negative* gain on this model "
          "(g(F_H2, T_in) ≈ −0.0017, g(F_H2, T_F1) ≈ −0.076): the published positive gains drive them the wrong "
          "way, and h2loop's tuned gains (sign from the gain matrix) saturate the input instead.", "",
          "## Disturbance rejection (2 % steps of the non-manipulated inputs, h2loop SIMC gains)", "",
          "Deviations from the references in %, counted from the moment each step is applied; 'at next step': "
          "just before the next disturbance (the end of the run for the last).", "",
          "| structure | input | peak F_H2 | peak F_CO | F_H2 at next step | F_CO at next step |",
          "|---|---|---|---|---|---|"]
    for s, d in res["disturbance"].items():
        for n, v in d.items():
            L.append(f"| {s} | {n} | {v['peak F_H2 [%]']:+.3f} % | {v['peak F_CO [%]']:+.3f} % | "
                     f"{v['end F_H2 [%]']:+.3f} % | {v['end F_CO [%]']:+.3f} % |")
    L += ["", "## Structure 1 from other operating points (Table 3 gains, +10 %/+10 %)", "",
          "| start | CO settling | CO overshoot | H2 settling | H2 overshoot |", "|---|---|---|---|---|"]
    for k, m in res["ops"].items():
        L.append(f"| {k} | {_f(m['CO change']['settling [s]'], '.0f')} | {m['CO change']['overshoot [%]']:.1f} % | "
                 f"{_f(m['H2 change']['settling [s]'], '.0f')} | {m['H2 change']['overshoot [%]']:.1f} % |")
    L += ["", "## The paper's claims", "", "| claim | verdict | evidence |", "|---|---|---|"]
    L += [f"| {a} | {b} | {c} |" for a, b, c in res["claims"]]
    L += ["", "## Figures", ""] + [f"- ![{n}]({n})" for n in figure_names]
    L += ["", "## Deviations and why", "",
          "- Structure 1's moves differ from Fig. 2 (F_W rises instead of falling): in this model F_CO is set by "
          "the WGS equilibrium of stage 3 and rises 2.4 % per % of ethanol (spec §11, weakness 1), so more "
          "water is needed to hold CO down while ethanol raises H2.",
          "- Structures 3-5: the published targets need input moves beyond the actuator limits here (table above); "
          "they are reported as not reachable, with the saturated moves.",
          "- Table 3's temperature-loop gains (1e4-1e6) are read in absolute SI units (K per mol/s) as spec §15 "
          "says; the paper does not state its units.", ""]
    return "\n".join(L)

"""report.md of the garcia2012 study: controllability, tuning, tracking, reachability, disturbances."""

from __future__ import annotations

import math

import numpy as np

from ..analysis import condition_number, mri, rga
from ..systems import reformer as ref
from .comparison import fmt_change, fmt_number
from .garcia2012_report import _status

__all__ = ["report_text"]


def _f(x, spec=".3g"):
    if x is None:
        return "–"
    if isinstance(x, float) and math.isnan(x):
        return "not settled"
    return format(x, spec)


def _ov(x) -> str:
    """An overshoot in % (never ``-0.0 %``)."""
    if x is None or math.isnan(x):
        return "–"
    return f"{0.0 if abs(x) < 0.05 else x:.1f} %"


def _gain_units(name: str) -> str:
    """Units of a loop's (Kp; Ki) when the input ``name`` drives a flow in mol/s (docs/studies/garcia2012.md §4)."""
    unit = ref.unit(name)
    u = f"({unit})/(mol/s)" if "/" in unit else f"{unit}/(mol/s)"
    return f"{u}; {u}/s"


def _optimised(res) -> list[str]:
    """The optimisation tuner's table (tuning section)."""
    from .garcia2012_optimise import DELTA, HORIZON, WEIGHT

    L = [
        "",
        f"Optimised: SIMC gains refined by Nelder-Mead (`h2loop.analysis.optimize_pi`, each gain scaled by "
        f"×0.1…×10, a fixed budget of closed-loop runs) to minimise J = ISE of the F_H2 and F_CO errors + "
        f"λ ∫ (input moves per 1 s tick)² dt, errors and moves relative and divided by the change size "
        f"δ = {100 * DELTA:g} % (J in s), λ = {WEIGHT:g}, on a {HORIZON:.0f} s scenario: CO reference +δ at "
        "20 s, H2 reference +δ (structures 1-2), −δ (3, 5) or held (4) at 250 s, changes reachable at "
        "steady state on this model. Settling and overshoot: the published set-point test with these "
        "gains (also in the tracking table below).",
        "",
        "| structure | optimised Kp1, Ki1, Kp2, Ki2 | J SIMC [s] | J optimised [s] | runs | CO change: settling "
        "| overshoot | H2 change: settling | overshoot |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s, o in res.get("optimised", {}).items():
        m = o.get("setpoint test")
        if m is None:
            continue
        g = ", ".join(f"{x:.3g}" for x in o["gains"])
        L.append(
            f"| {s} | {g} | {o['cost SIMC']:.4g} | {o['cost']:.4g} | {o['evaluations']} | "
            f"{_f(m['CO change']['settling [s]'], '.0f')} | {_ov(m['CO change']['overshoot [%]'])} | "
            f"{_f(m['H2 change']['settling [s]'], '.0f')} | {_ov(m['H2 change']['overshoot [%]'])} |"
        )
    return L


def report_text(res, comparison_md: str, captions: dict) -> str:
    """report.md of the study; ``captions``: file name → caption of each figure written."""
    L = [
        "# garcia2012: decentralised PI control of an ethanol steam reformer",
        "",
        "García, Serra, Llorca, Riera (2012), *Design of linear controllers applied to an ethanol steam "
        "reformer for PEM fuel cell applications*, reproduced on the model of docs/models/reformer.md "
        "(parameter set `garcia2012`, 15 nodes per stage, 285 states). The paper's own model "
        "constants are not public: the model is calibrated to Table 2, the 11 s delay and the H2 "
        "optimum in T_F2 (docs/studies/garcia2012.md §1), so closed-loop numbers are this model's, not García's."
        + (" **Quick mode**: structure 1 only, short horizons." if res["quick"] else ""),
        "",
        "## Published versus reproduced",
        "",
        comparison_md,
        "## Nominal point and dynamics",
        "",
        f"- outlet F_H2 = {res['y0'][0]:.6g} mol/s, F_CO = {res['y0'][1]:.6g} mol/s (Table 2: 6.39e-3, "
        "1.34e-4);",
        f"- C, H, O atom balances closed to {res['atom_closure']:.1e} relative;",
        f"- pure delay (t2% of F_H2 after a +10 % F_E step): {res['t2']:.2f} s (paper: ≈ 11 s).",
        "",
        "## Controllability: all 30 pairings (scaled gains, central differences h = 0.01)",
        "",
        "Gain matrix (rows F_H2, F_CO; columns F_E, F_W, T_in, T_F1, T_F2, T_F3):",
        "",
        "| | " + " | ".join(("F_E", "F_W", "T_in", "T_F1", "T_F2", "T_F3")) + " |",
        "|---" * 7 + "|",
    ]
    for name, row in zip(("F_H2", "F_CO"), res["G"], strict=True):
        L.append(f"| {name} | " + " | ".join(f"{v:.4f}" for v in row) + " |")
    G10 = np.asarray(res["G_10pct"])[:, :2]
    L += [
        "",
        "Large-signal flow block (+10 % forward steps of F_E, F_W; reference values in "
        "docs/studies/garcia2012.md §2: [[0.8217, 0.1070], "
        f"[2.5135, −1.1071]], λ11 = 0.772, CN = 6.84): [[{G10[0, 0]:.4f}, {G10[0, 1]:.4f}], "
        f"[{G10[1, 0]:.4f}, {G10[1, 1]:.4f}]], λ11 = {rga(G10)[0, 0]:.3f}, CN = {condition_number(G10):.3g}, "
        f"MRI = {mri(G10):.3g}.",
    ]
    L += [
        "",
        "| rank | pairing (H2, CO) | λ11 | RGA number | NI | CN | MRI | viable | Table 1 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    table1 = {v: k for k, v in ref.STRUCTURES.items()}
    for r in res["ranking"]:
        s = table1.get(tuple(r["inputs"]), "")
        L.append(
            f"| {r['rank']} | {r['inputs'][0]}→H2, {r['inputs'][1]}→CO | {r['lambda11']:.3f} | "
            f"{fmt_number(r['rga_number'], 3)} | {fmt_number(r['niederlinski'], 3)} | "
            f"{fmt_number(r['condition_number'], 3)} | {fmt_number(r['mri'], 3)} | {'yes' if r['viable'] else 'no'} | "
            f"{s} |"
        )
    L += [
        "",
        "## Tuning (FOPDT of simulated +1 % steps; PI gains in absolute units, parallel form)",
        "",
        "ZN: Ziegler-Nichols reaction curve (tangent fit), as the paper's Z-N rows. SIMC: Skogestad's rule "
        "on the "
        "least-squares FOPDT with τc = max(2L, T/3); these are the 'h2loop SIMC' gains of the closed loops "
        "(signs from the gain matrix). Gains in units of the manipulated input per mol/s of the controlled flow, "
        "integral gains per second (docs/studies/garcia2012.md §4); the FOPDT gain K is scaled (per unit).",
        "",
        "| structure | loop | units of Kp; Ki | K | L [s] | T [s] (least squares) | ZN Kp | ZN Ki | SIMC Kp | "
        "SIMC Ki | Table 3 Kp | Table 3 Ki |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s, tn in res["tuning"].items():
        pub = res["closed"].get(s, {}).get("Table 3", {}).get("gains")
        for k in (1, 2):
            lp = tn[f"loop{k}"]
            fo = lp["fopdt"]["least_squares"]
            zn, sm = lp["zn"], lp["simc"]
            fk = (
                f"{fo.gain:.3g} | {fo.dead_time:.1f} | {fo.time_constant:.1f}"
                if not isinstance(fo, str)
                else "fit failed | | "
            )
            L.append(
                f"| {s} | {lp['input']}→{lp['output']} | {_gain_units(lp['input'])} | {fk} | "
                f"{_f(zn and zn.kp)} | {_f(zn and zn.ki)} | "
                f"{_f(sm and sm.kp)} | {_f(sm and sm.ki)} | {_f(pub and pub[2 * k - 2])} | "
                f"{_f(pub and pub[2 * k - 1])} |"
            )
    L += _optimised(res)
    L += [
        "",
        "## Set-point tracking (published scenarios)",
        "",
        "Settling: both outputs within 2 % of the change (relative to the references) for good; overshoot "
        "in % "
        "of the change; moves in % of nominal at the end of each window ('lim': at the actuator limit); gains "
        "in the units of the tuning table.",
        "",
        "| structure | gains | Kp1, Ki1, Kp2, Ki2 | CO change: settling | overshoot | H2 change: settling | "
        "overshoot | final moves | status |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s, byg in res["closed"].items():
        for label, m in byg.items():
            mv = ", ".join(
                f"{n} {fmt_change(v)}{' lim' if m['H2 change']['saturated'][n] else ''}"
                for n, v in m["H2 change"]["moves [%]"].items()
            )
            g = ", ".join(f"{x:.3g}" for x in m["gains"])
            L.append(
                f"| {s} | {label} | {g} | {_f(m['CO change']['settling [s]'], '.0f')} | "
                f"{_ov(m['CO change']['overshoot [%]'])} | {_f(m['H2 change']['settling [s]'], '.0f')} | "
                f"{_ov(m['H2 change']['overshoot [%]'])} | {mv} | {_status(res, s)} |"
            )
    L += [
        "",
        "## Reachability on this model (steady state, actuator limits of docs/studies/garcia2012.md §4)",
        "",
        "| structure | target (H2, CO) | inputs | steady moves needed | small-signal estimate | within "
        "limits |",
        "|---|---|---|---|---|---|",
    ]
    for s, rr in res["reach"].items():
        for label, r in rr.items():
            mv = ", ".join(fmt_change(m, 2) for m in r["moves [%]"]) if r["converged"] else "no steady solution"
            lin = ", ".join(fmt_change(m) for m in r["linear moves [%]"])
            L.append(
                f"| {s} | {label}: {fmt_change(r['d_H2 [%]'], 0)}, {fmt_change(r['d_CO [%]'], 0)} | "
                f"{', '.join(r['inputs'])} | "
                f"{mv} | {lin} | {'yes' if r['within_limits'] else 'no'} |"
            )
    L += [
        "",
        "Structures 4 and 5 pair F_H2 with inputs of tiny, *negative* gain on this model "
        "(g(F_H2, T_in) ≈ −0.0017, g(F_H2, T_F1) ≈ −0.076): the published positive gains drive them the "
        "wrong "
        "way, and h2loop's tuned gains (sign from the gain matrix) saturate the input instead.",
        "",
        "## Disturbance rejection (2 % steps of the non-manipulated inputs, h2loop SIMC gains)",
        "",
        "Deviations from the references in %, counted from the moment each step is applied; 'at next step': "
        "just before the next disturbance (the end of the run for the last).",
        "",
        "| structure | input | peak F_H2 | peak F_CO | F_H2 at next step | F_CO at next step |",
        "|---|---|---|---|---|---|",
    ]
    for s, d in res["disturbance"].items():
        for n, v in d.items():
            L.append(
                f"| {s} | {n} | {fmt_change(v['peak F_H2 [%]'], 3)} | {fmt_change(v['peak F_CO [%]'], 3)} | "
                f"{fmt_change(v['end F_H2 [%]'], 3)} | {fmt_change(v['end F_CO [%]'], 3)} |"
            )
    L += [
        "",
        "## Structure 1 from other operating points (Table 3 gains, +10 %/+10 %)",
        "",
        "| start | CO settling | CO overshoot | H2 settling | H2 overshoot |",
        "|---|---|---|---|---|",
    ]
    for k, m in res["ops"].items():
        L.append(
            f"| {k} | {_f(m['CO change']['settling [s]'], '.0f')} | {_ov(m['CO change']['overshoot [%]'])} "
            f"| {_f(m['H2 change']['settling [s]'], '.0f')} | {_ov(m['H2 change']['overshoot [%]'])} |"
        )
    L += ["", "## The paper's claims", "", "| claim | verdict | evidence |", "|---|---|---|"]
    L += [f"| {a} | {b} | {c} |" for a, b, c in res["claims"]]
    L += ["", "## Figures", ""]
    for name, caption in captions.items():
        L += [f"![{caption}]({name})", ""]
    L += [
        "",
        "## Deviations and why",
        "",
        "- Structure 1's moves differ from Fig. 2 (F_W rises instead of falling): in this model F_CO is set "
        "by "
        "the WGS equilibrium of stage 3 and rises 2.4 % per % of ethanol (docs/studies/garcia2012.md §3 and "
        "§5), so more "
        "water is needed to hold CO down while ethanol raises H2.",
        "- Structures 3-5: the published targets need input moves beyond the actuator limits here (table "
        "above); "
        "they are reported as not reachable, with the saturated moves.",
        "- Table 3's temperature-loop gains (1e4-1e6) are read in absolute units (K per mol/s, integral gains "
        "per second; docs/studies/garcia2012.md §4); the paper does not state its units.",
        "",
    ]
    return "\n".join(L)

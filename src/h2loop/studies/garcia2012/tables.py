"""The tables of the garcia2012 report, one function per section of the paper (:mod:`.report` assembles them)."""

from __future__ import annotations

import math

import numpy as np

from ...analysis import condition_number, mri, rga
from ...systems import reformer as ref
from ..comparison import fmt_change, fmt_number
from ..report import Paragraph, Table
from .model import INPUT_NAMES
from .reachability import status

__all__ = ["gains_table", "large_signal", "ranking_table", "tuning_table", "optimised_table", "tracking_table",
           "reach_table", "disturbance_table", "ops_table", "claims_table"]


def _f(x, spec=".3g") -> str:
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


def gains_table(G) -> Table:
    """The scaled gain matrix (rows F_H2, F_CO; columns the six inputs)."""
    return Table(("", *INPUT_NAMES), tuple((name, *(f"{v:.4f}" for v in row))
                                         for name, row in zip(("F_H2", "F_CO"), np.asarray(G).tolist(), strict=True)))


def large_signal(G_10pct) -> Paragraph:
    """The flow block of the +10 % forward-step gains against the model's reference values."""
    G10 = np.asarray(G_10pct)[:, :2]
    return Paragraph(
        "Large-signal flow block (+10 % forward steps of F_E, F_W; reference values in "
        "docs/studies/garcia2012.md §2: [[0.8217, 0.1070], "
        f"[2.5135, −1.1071]], λ11 = 0.772, CN = 6.84): [[{G10[0, 0]:.4f}, {G10[0, 1]:.4f}], "
        f"[{G10[1, 0]:.4f}, {G10[1, 1]:.4f}]], λ11 = {rga(G10)[0, 0]:.3f}, CN = {condition_number(G10):.3g}, "
        f"MRI = {mri(G10):.3g}.")


def ranking_table(ranking) -> Table:
    """All 30 pairings, best first, with Table 1's number of each structure among them."""
    table1 = {v: k for k, v in ref.STRUCTURES.items()}
    rows = tuple(
        (str(r["rank"]), f"{r['inputs'][0]}→H2, {r['inputs'][1]}→CO", f"{r['lambda11']:.3f}",
         fmt_number(r["rga_number"], 3), fmt_number(r["niederlinski"], 3), fmt_number(r["condition_number"], 3),
         fmt_number(r["mri"], 3), "yes" if r["viable"] else "no", str(table1.get(tuple(r["inputs"]), "")))
        for r in ranking)
    return Table(("rank", "pairing (H2, CO)", "λ11", "RGA number", "NI", "CN", "MRI", "viable", "Table 1"), rows)


def tuning_table(res) -> Table:
    """Each structure's FOPDT fits and its ZN, SIMC and Table 3 gains."""
    rows = []
    for s, tn in res.tuning.items():
        pub = res.closed[s].table3.gains if s in res.closed else None
        for k, lp in enumerate(tn.loops, 1):
            fo = lp.least_squares
            fk = (f"{fo.gain:.3g}", f"{fo.dead_time:.1f}", f"{fo.time_constant:.1f}") if not isinstance(fo, str) \
                else ("fit failed", "", "")
            zn, sm = lp.zn, lp.simc
            rows.append((str(s), f"{lp.input}→{lp.output}", _gain_units(lp.input), *fk, _f(zn and zn.kp),
                         _f(zn and zn.ki), _f(sm and sm.kp), _f(sm and sm.ki), _f(pub and pub[2 * k - 2]),
                         _f(pub and pub[2 * k - 1])))
    return Table(("structure", "loop", "units of Kp; Ki", "K", "L [s]", "T [s] (least squares)", "ZN Kp", "ZN Ki",
                  "SIMC Kp", "SIMC Ki", "Table 3 Kp", "Table 3 Ki"), tuple(rows))


def optimised_table(res) -> Table:
    """The optimisation tuner's gains, costs and set-point test per structure."""
    rows = []
    for s, o in res.optimised.items():
        m = res.closed[s].optimised
        rows.append((str(s), ", ".join(f"{x:.3g}" for x in o.gains), f"{o.cost_simc:.4g}", f"{o.cost:.4g}",
                     str(o.evaluations), _f(m.co.settling, ".0f"), _ov(m.co.overshoot), _f(m.h2.settling, ".0f"),
                     _ov(m.h2.overshoot)))
    return Table(("structure", "optimised Kp1, Ki1, Kp2, Ki2", "J SIMC [s]", "J optimised [s]", "runs",
                  "CO change: settling", "overshoot", "H2 change: settling", "overshoot"), tuple(rows))


def tracking_table(res) -> Table:
    """Every set-point test: settling, overshoot, final moves and the reachability of its targets."""
    rows = []
    for s, tests in res.closed.items():
        for label, m in tests.by_label().items():
            mv = ", ".join(f"{n} {fmt_change(v)}{' lim' if m.h2.saturated[n] else ''}" for n, v in m.h2.moves.items())
            rows.append((str(s), label, ", ".join(f"{x:.3g}" for x in m.gains), _f(m.co.settling, ".0f"),
                         _ov(m.co.overshoot), _f(m.h2.settling, ".0f"), _ov(m.h2.overshoot), mv,
                         status(res.reach[s].published)))
    return Table(("structure", "gains", "Kp1, Ki1, Kp2, Ki2", "CO change: settling", "overshoot",
                  "H2 change: settling", "overshoot", "final moves", "status"), tuple(rows))


def reach_table(res) -> Table:
    """The steady moves each structure needs for its targets, and whether they are within the limits."""
    rows = []
    for s, tg in res.reach.items():
        for label, r in (("published", tg.published), ("CO only", tg.co_only), ("10 %/10 %", tg.ten_ten)):
            mv = ", ".join(fmt_change(m, 2) for m in r.moves) if r.converged else "no steady solution"
            rows.append((str(s), f"{label}: {fmt_change(r.d_h2, 0)}, {fmt_change(r.d_co, 0)}", ", ".join(r.inputs),
                         mv, ", ".join(fmt_change(m) for m in r.linear_moves), "yes" if r.within_limits else "no"))
    return Table(("structure", "target (H2, CO)", "inputs", "steady moves needed", "small-signal estimate",
                  "within limits"), tuple(rows))


def disturbance_table(res) -> Table:
    """The response to each 2 % step of a non-manipulated input."""
    rows = tuple((str(s), n, fmt_change(v.peak_h2, 3), fmt_change(v.peak_co, 3), fmt_change(v.end_h2, 3),
                  fmt_change(v.end_co, 3)) for s, d in res.tests.disturbance.items() for n, v in d.items())
    return Table(("structure", "input", "peak F_H2", "peak F_CO", "F_H2 at next step", "F_CO at next step"), rows)


def ops_table(res) -> Table:
    """Structure 1's set-point test from each operating point."""
    rows = tuple((k, _f(m.co.settling, ".0f"), _ov(m.co.overshoot), _f(m.h2.settling, ".0f"), _ov(m.h2.overshoot))
                 for k, m in res.tests.ops.items())
    return Table(("start", "CO settling", "CO overshoot", "H2 settling", "H2 overshoot"), rows)


def claims_table(claims) -> Table:
    return Table(("claim", "verdict", "evidence"), tuple(tuple(c) for c in claims))

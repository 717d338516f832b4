"""The hybrid study's report as a :class:`~h2loop.studies.report.Report`: the method, the answer, the designs by
energy manager, the stack-only baseline, the findings and the comparison with the reference numbers."""

from __future__ import annotations

import numpy as np

from ..comparison import fmt_number
from ..report import Comparison, Items, Paragraph, Report, Section, Table
from .analysis import CAP, M, answer_text
from .cases import EMS, GRIDS

__all__ = ["build"]

TITLE = "Hybrid bicycle: can a smaller stack with a battery ride the hung2020 slopes?"
_EMS_HEADER = ("energy manager", "designs", "ride", "charge sustained", "H2 [g/km]", "SOC-corrected [g/km]", "ΔSOC",
               "max ramp [W/s]", "RMS ramp [W/s]", "p95 ramp [W/s]", "at ramp limit", "time > 250 W [s]")
_RIDES = ("A design *rides* when it finishes, keeps v ≥ 0.97 v_ref after 200 m and keeps SOC in [0, 1]; it "
          "sustains the charge when |ΔSOC| ≤ 0.01. SOC-corrected hydrogen is undefined (left out) where the stack "
          "delivered less than 1 J (thermostat never on). Ramp statistics are over the EMS ticks, "
          "r_m = (P_m − P_{m−1})/T_e; time > 250 W is the shaft power above the pedelec rating.")


def _ems_table(df, route) -> Table:
    """Per energy manager on ``route``: designs, riding designs, and ranges of the main metrics."""
    rows = []
    for ems in EMS:
        e = df[(df["route"] == route) & (df["ems"] == ems) & (df["status"] == "ok")]
        if e.empty:
            continue

        def rng(metric, digits=4, e=e):
            v = e[M(metric)]
            return f"{fmt_number(v.min(), digits)} – {fmt_number(v.max(), digits)}"

        sustained = int((e[M("charge sustained")] > 0.5).sum())
        cells = [rng("hydrogen [g/km]"), rng("SOC-corrected hydrogen [g/km]"), rng("SOC change [-]", 3),
                 rng("max stack ramp [W/s]"), rng("RMS stack ramp [W/s]"), rng("p95 stack ramp [W/s]"),
                 rng("share of EMS ticks at the ramp limit [-]", 3), rng("time above rating [s]")]
        rows.append((ems, str(len(e)), str(int(e["rides"].sum())), str(sustained), *cells))
    return Table(_EMS_HEADER, tuple(rows))


def _findings(df) -> list[str]:
    ok = df[df["status"] == "ok"]
    out = []
    over = ok[ok[M("peak charge C-rate [1/h]")] > 1.0]
    out.append(f"Charging above 1 C (the 10 Hz charge protection acts on a stale demand): "
               f"{len(over)} of {len(ok)} designs, peak {fmt_number(ok[M('peak charge C-rate [1/h]')].max())} C.")
    th = ok[ok["ems"] == "thermostat"]
    low = th[th[M("cell_voltage_window_left")] > 0.5]
    out.append(f"Thermostat runs that leave the 3.0-4.2 V cell window (launch with the stack off): {len(low)} of "
               f"{len(th)}; lowest bus voltage {fmt_number(th[M('min bus voltage [V]')].min())} V.")
    never = th[(th["route"] == "R1") & ~np.isfinite(th[M("SOC-corrected hydrogen [g/km]")])]
    out.append(f"Thermostat designs that ride R1 on the battery alone (SOC never falls to 0.65, the stack stays "
               f"off): {len(never)} of {int((th['route'] == 'R1').sum())}, from "
               f"{fmt_number(never[CAP].min()) if len(never) else '–'} Ah.")
    out.append(f"Largest stack ramp {fmt_number(ok[M('max stack ramp [W/s]')].max())} W/s: above the 50 W/s ramp "
               "limit where the charge protection cuts the command (counted as at the limit).")
    return out


def _axis(values) -> str:
    """``20, 21, …, 40`` for an evenly spaced axis of more than four values, else every value."""
    v = [float(x) for x in values]
    if len(v) > 4 and np.allclose(np.diff(v), v[1] - v[0]):
        return f"{v[0]:g}, {v[1]:g}, …, {v[-1]:g}"
    return ", ".join(f"{x:g}" for x in v)


def _baseline(bases: dict) -> Section:
    rows = tuple((route, f"{k:g}", fmt_number(v["hydrogen [g/km]"]), fmt_number(v["min speed after 200 m [m/s]"]),
                  "yes" if v["ride feasible"] else "no")
                 for route, base in bases.items() for k, v in sorted(base.items()))
    return Section("Stack-only baseline (the e-bike, PI speed control, same routes by distance)", (Table(
        ("route", "cells", "H2 [g/km]", "lowest speed after 200 m [m/s]", "holds 10.19 m/s"), rows),))


def _method(res, quick) -> Paragraph:
    n = sum(v["designs"] for v in res.info.values())
    grids = {r: GRIDS[(quick, r)] for r in ("R1", "R2") if (quick, r) in GRIDS}
    grid_text = "; ".join(f"{r}: k ∈ {{{_axis(g[0])}}} × Q ∈ {{{_axis(g[1])}}} Ah" for r, g in grids.items())
    return Paragraph(
        "Method: docs/studies/hybrid_bicycle.md §1 and §2. The fuel-cell + battery bicycle (stack → buck-boost "
        "DC/DC → 36 V battery bus → hub motor) rides the reference routes by distance at 10.19 m/s (RK4, 1 ms; "
        "10 ms ticks; EMS at 10 Hz). "
        f"{n} designs through `h2loop sweep`, one sweep per energy manager and route ({grid_text}); the sweep "
        "files are in `sweeps/` and re-run with `h2loop sweep`." + (" Reduced run (--quick)." if quick else ""))


def build(res, rows, figures, quick: bool) -> Report:
    """The report from the study's :class:`~.study.Results`, the comparison ``rows`` and ``figures``."""
    routes = [r for r in ("R1", "R2") if (quick, r) in GRIDS]
    answer = Section("Answer", (*(Paragraph(answer_text(a, 10.19)) for a in res.answers), Paragraph(
        "Energy balance (stack + battery chemical energy against motor input + converter and battery losses, "
        f"relative): largest residual over all designs {res.residual:.2e} (≤ 1e-6 required).")))
    by_ems = Section("Designs by energy manager", (*(b for r in routes for b in (Paragraph(f"Route {r}:"),
                                                                                 _ems_table(res.designs, r))),
                                                   Paragraph(_RIDES)))
    comparison = Comparison(before=(Paragraph(
        "The reference numbers of docs/studies/hybrid_bicycle.md §3: the stack-only e-bike by distance from an "
        "independent implementation and the quasi-static estimates of the design specification, which are not "
        "test values."),))
    sections = (answer, by_ems, _baseline(res.baselines), Section("Findings", (Items(tuple(_findings(res.designs))),)),
                comparison)
    return Report(TITLE, (_method(res, quick),), tuple(rows), sections, tuple(figures))

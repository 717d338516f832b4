"""The chain study's report as a :class:`~h2loop.studies.report.Report`: what was run, the comparison with the
reference values, what the chain reveals, the balances, the buffer sweep and the cost of a ride."""

from __future__ import annotations

from ..comparison import fmt_number
from ..report import Comparison, Items, Paragraph, Report, Section, Table

__all__ = ["build"]

_METHOD = ("Parameter set `ethanol_bicycle` (docs/models/chain.md): García et al. (2012)'s reformer "
           "(σ = 1.6 tubes), a condenser, a PrOx, a 10 L hydrogen buffer with a continuous purge bleed, Hung & "
           "Lim (2020)'s 40-cell stack on reformate (Nernst on the anode H2 pressure, CO overpotential, "
           "cathode at λ_air = 2), DC/DC, hub motor and bicycle under PI speed control at 10.19 m/s, on the "
           "0 / 1.7 / 2.6 % staircase. Tick scheme of the chain (solver `cosim`): every 1 s the reformer "
           "advances by RK4 at 50 ms, the bicycle at 1 ms under its 10 ms controller, the buffer at 0.1 s, "
           "coupled by tick means.")


def _reveals(s) -> Section:
    bike, ch = s["pure-hydrogen bicycle"], s["chain"]
    return Section("What the chain reveals", (Items((
        f"**Ethanol per km: {s['ethanol per km [g/km]']:.3f} g/km**; system efficiency (stack electrical "
        f"energy / ethanol LHV, 1235.23 kJ/mol liquid) **{s['system efficiency [-]']:.4f}**, at the wheel "
        f"{s['wheel efficiency [-]']:.4f}. Neither counts the furnace and vaporiser heat, which the purge "
        "bleed's LHV about covers (docs/studies/ethanol_bicycle.md §3).",
        f"**Against pure hydrogen** (the hung2020 stack at {bike['fuel pressure [bar]']:g} bar, same route "
        f"and speed loop): {bike['distance [m]']:.1f} m against the chain's {ch['final distance [m]']:.1f} m;"
        f" stack energy {bike['stack energy [J]'] / 1e3:.1f} kJ against {ch['final stack energy [J]'] / 1e3:.1f}"
        f" kJ; hydrogen {bike['hydrogen used [mol]']:.4f} mol against the chain's "
        f"{ch['final H2 consumed [mol]']:.4f} mol consumed (crossover included), i.e. "
        f"{bike['hydrogen used [mol]'] / bike['stack energy [J]'] * 1e6:.3f} against "
        f"{ch['final H2 consumed [mol]'] / ch['final stack energy [J]'] * 1e6:.3f} mol per MJ at the stack "
        "(reformate's lower H2 pressure and the CO loss lower the cell voltage). The chain's reformer made "
        f"{ch['final H2 produced [mol]']:.4f} mol: the purge bleed and the PrOx take the rest.",
        f"**Buffer**: lowest pressure {ch['min buffer pressure [bar]']:.3f} bar on the ride, assist derate "
        f"for {ch['derate time [s]']:g} s (lowest s_p {ch['min PAS derate [-]']:.3f}). The reformer "
        "cannot follow 40 s grade steps (its transport delay is 15-45 s); the buffer absorbs the difference.",
        f"**CO**: the anode holds at most {s['ride max anode CO [ppm]']:.3f} ppm on the ride and "
        f"{s['worst anode CO [ppm]']:.3f} ppm over the whole sweep (PrOx at λ = 2.5).")),))


def _balances(s) -> Section:
    rows = [(f"downstream {e} atoms, max relative residual", f"{v:.1e}")
            for e, v in s["atom balance closure [-]"].items()]
    rows.append(("H2 ledger (produced − oxidised − consumed − purged − Δ buffer), max",
                 f"{s['H2 ledger residual [mol]']:.1e} mol"))
    rows += [(f"across the reformer R_e, {e} at the end", f"{v:.4g} mol")
             for e, v in s["reformer residual [mol]"].items()]
    rows += [(f"across the reformer, peak of R_e / atoms fed, {e}", f"{v:.3f}")
             for e, v in s["reformer residual peak fraction [-]"].items()]
    return Section("Balances", (Table(("balance", "value"), tuple(rows)), Paragraph(
        "The downstream balances close to rounding because every connecting flow is a tick mean and every "
        "totaliser advances by the same means. The residual across the reformer does not close in transients "
        "and is not forced to: garcia2012 advects the total molar flow as a front, so a feed step reaches the "
        "outlet only after the transport delay, as if gas were stored (docs/studies/ethanol_bicycle.md §3).")))


def _sweep(res, s) -> Section:
    mins = res.minimum["per tuning"]
    sps = sorted({float(v) for t in res.sweep.values() for v in t["setpoint [bar]"]})
    rows = tuple((name, ", ".join(fmt_number(x, 3) for x in res.tunings[name]),
                  *("–" if per.get(sp) is None else f"{per[sp]:g}" for sp in sps)) for name, per in mins.items())
    v, at = s["minimum buffer volume [L]"], s["minimum buffer volume at"]
    best = (f"**Minimum buffer volume: {v:g} L** ({at['tuning']} tuning, set-point {at['setpoint [bar]']:g} bar)."
            if v is not None else "No design of the grid avoids the derate.")
    return Section("The buffer sweep", (
        Paragraph("Smallest buffer volume [L] whose assist derate never acts (the stack is never starved), per "
                  "reformer tuning and pressure set-point ('–': none in the grid):"),
        Table(("tuning", "gains (K_p1, K_i1, K_p2, K_i2)", *(f"{sp:g} bar" for sp in sps)), rows),
        Paragraph(f"{best} Worst anode CO over the sweep: {s['worst anode CO [ppm]']:.3f} ppm. A higher set-point "
                  "gives the buffer more headroom above the derate band, at the price of a stronger bleed (the "
                  "purge flow grows with p_B − p_amb).")))


def _cost(s, duration) -> Section:
    return Section("Cost of a ride", (Paragraph(
        f"Chain ride of {duration:g} s: {s['simulation wall time [s]']:.2f} s wall "
        f"({s['simulation CPU time [s]']:.2f} s CPU), warm; the pure-hydrogen bicycle over the same time: "
        f"{s['pure-hydrogen bicycle wall time [s]']:.2f} s ({s['pure-hydrogen bicycle CPU time [s]']:.2f} s "
        f"CPU): ratio {s['ride cost ratio [-]']:.2f} (CPU {s['ride CPU ratio [-]']:.2f}). The buffer sweep: "
        f"{s['sweep designs']} designs in {s['sweep wall time [s]']:.1f} s wall, compilation included."),))


def build(study, res, s, rows, figures) -> Report:
    """The report of ``study`` from its results ``res``, its ``summary.json`` numbers ``s``, the comparison
    ``rows`` and ``figures``."""
    intro = []
    if study.quick:
        st = res.setup
        intro.append(Paragraph(f"*Reduced run ({st.duration:g} s ride, {st.sweep_duration:g} s sweep rides, "
                               f"{s['sweep designs']} designs, no flat ride): the 1 h reference values are not "
                               "computed.*"))
    intro.append(Paragraph(_METHOD))
    comparison = Comparison(before=(Paragraph("Reference values of an independent implementation of the same "
                                              "model and tick scheme (docs/studies/ethanol_bicycle.md §2):"),))
    sections = (comparison, _reveals(s), _balances(s), _sweep(res, s), _cost(s, res.setup.duration))
    return Report(study.title, tuple(intro), tuple(rows), sections, tuple(figures))

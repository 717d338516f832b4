"""The chain study's comparison with the reference values and its report text."""

from __future__ import annotations

import numpy as np

from ..systems.ethanol_bicycle_init import steady_chain
from .comparison import Row, fmt_number, markdown_table

__all__ = ["comparison_rows", "report_text", "CAUSES"]

CAUSES = {"not run": "not run in the reduced mode (a 240 s ride, no flat ride)"}


def _at(c, label, t):
    i = int(np.argmin(np.abs(np.asarray(c["time [s]"]) - t)))
    return float(np.asarray(c[label])[i]) if abs(float(c["time [s]"][i]) - t) < 1e-9 else None


def _values(runs) -> dict:
    s = runs["stair"]
    c, m = s["traj"].columns, s["summary"]
    st = steady_chain(runs["ps"])
    out = {"coupling_p_b_240": _at(c, "buffer pressure [bar]", 240.0),
           "stair_min_p_b": float(np.min(np.asarray(c["buffer pressure [bar]"])[np.asarray(c["time [s]"]) <= 240])),
           "stair_min_derate": float(np.min(np.asarray(c["PAS derate [-]"])[np.asarray(c["time [s]"]) <= 240])),
           "stair_derate_time": m["derate time [s]"],
           "init_p_h2": float(c["anode H2 pressure [bar]"][0]), "init_f_h2": 1e3 * float(c["reformer H2 [mol/s]"][0]),
           "init_air": 1e3 * float(c["air to PrOx [mol/s]"][0])}
    out["init_z_e"] = float(st["z"][0])
    if m["final distance [m]"] and float(c["time [s]"][-1]) >= 3600.0:
        out |= _cumulative("stair", m) | {"stair_max_co": m["max anode CO [ppm]"]}
    if "flat" in runs:
        out |= _cumulative("flat", runs["flat"]["summary"])
    return out


def _cumulative(prefix, m) -> dict:
    return {f"{prefix}_distance": m["final distance [m]"], f"{prefix}_ethanol": m["final ethanol used [mol]"],
            f"{prefix}_g_per_km": m["ethanol per km [g/km]"], f"{prefix}_h2_produced": m["final H2 produced [mol]"],
            f"{prefix}_h2_oxidised": m["final H2 oxidised [mol]"],
            f"{prefix}_h2_consumed": m["final H2 consumed [mol]"],
            f"{prefix}_h2_purged": m["final H2 purged [mol]"], f"{prefix}_e_fc": m["final stack energy [J]"] / 1e6,
            f"{prefix}_w_m": m["final wheel energy [J]"] / 1e6, f"{prefix}_eta_sys": m["system efficiency [-]"],
            f"{prefix}_eta_wheel": m["wheel efficiency [-]"]}


def comparison_rows(runs, pub, setup) -> list[Row]:
    """One row per reference value (reproduced ``None`` where the reduced run has no such number)."""
    vals = _values(runs)
    rows = []
    for key, ref in pub.items():
        v = vals.get(key)
        rows.append(Row(ref["quantity"], ref["unit"], float(ref["value"]), v, ref["source"], ref.get("note", ""),
                        "" if v is not None else "not run"))
    return rows


def report_text(title, runs, summary, rows, setup, quick) -> str:
    """``report.md``: what was run, the table, the balances, the comparison and the sweep's findings."""
    s, bike = summary, summary["pure-hydrogen bicycle"]
    ch = s["chain"]
    lines = [f"# {title}", ""]
    if quick:
        lines += [f"*Reduced run ({setup.duration:g} s ride, {setup.sweep_duration:g} s sweep rides, "
                  f"{s['sweep designs']} designs, no flat ride): the 1 h reference values are not computed.*", ""]
    lines += ["Parameter set `ethanol_bicycle` (docs/models/chain.md): García et al. (2012)'s reformer "
              "(σ = 1.6 tubes), a condenser, a PrOx, a 10 L hydrogen buffer with a continuous purge bleed, Hung & "
              "Lim (2020)'s 40-cell stack on reformate (Nernst on the anode H2 pressure, CO overpotential, "
              "cathode at λ_air = 2), DC/DC, hub motor and bicycle under PI speed control at 10.19 m/s, on the "
              "0 / 1.7 / 2.6 % staircase. Tick scheme of the chain (solver `cosim`): every 1 s the reformer "
              "advances by RK4 at 50 ms, the bicycle at 1 ms under its 10 ms controller, the buffer at 0.1 s, "
              "coupled by tick means.", "",
              "## Published versus reproduced", "",
              "Reference values of an independent implementation of the same model and tick scheme "
              "(docs/studies/ethanol_bicycle.md §2):", "", markdown_table(rows),
              "## What the chain reveals", "",
              f"- **Ethanol per km: {s['ethanol per km [g/km]']:.3f} g/km**; system efficiency (stack electrical "
              f"energy / ethanol LHV, 1235.23 kJ/mol liquid) **{s['system efficiency [-]']:.4f}**, at the wheel "
              f"{s['wheel efficiency [-]']:.4f}. Neither counts the furnace and vaporiser heat, which the purge "
              "bleed's LHV about covers (docs/studies/ethanol_bicycle.md §3).",
              f"- **Against pure hydrogen** (the hung2020 stack at {bike['fuel pressure [bar]']:g} bar, same route "
              f"and speed loop): {bike['distance [m]']:.1f} m against the chain's {ch['final distance [m]']:.1f} m;"
              f" stack energy {bike['stack energy [J]'] / 1e3:.1f} kJ against {ch['final stack energy [J]'] / 1e3:.1f}"
              f" kJ; hydrogen {bike['hydrogen used [mol]']:.4f} mol against the chain's "
              f"{ch['final H2 consumed [mol]']:.4f} mol consumed (crossover included), i.e. "
              f"{bike['hydrogen used [mol]'] / bike['stack energy [J]'] * 1e6:.3f} against "
              f"{ch['final H2 consumed [mol]'] / ch['final stack energy [J]'] * 1e6:.3f} mol per MJ at the stack "
              "(reformate's lower H2 pressure and the CO loss lower the cell voltage). The chain's reformer made "
              f"{ch['final H2 produced [mol]']:.4f} mol: the purge bleed and the PrOx take the rest.",
              f"- **Buffer**: lowest pressure {ch['min buffer pressure [bar]']:.3f} bar on the ride, assist derate "
              f"for {ch['derate time [s]']:g} s (lowest s_p {ch['min PAS derate [-]']:.3f}). The reformer "
              "cannot follow 40 s grade steps (its transport delay is 15-45 s); the buffer absorbs the difference.",
              f"- **CO**: the anode holds at most {s['ride max anode CO [ppm]']:.3f} ppm on the ride and "
              f"{s['worst anode CO [ppm]']:.3f} ppm over the whole sweep (PrOx at λ = 2.5).",
              "", "## Balances", "",
              "| balance | value |", "|---|---|"]
    lines += [f"| downstream {e} atoms, max relative residual | {v:.1e} |"
              for e, v in s["atom balance closure [-]"].items()]
    ledger = s["H2 ledger residual [mol]"]
    lines += [f"| H2 ledger (produced − oxidised − consumed − purged − Δ buffer), max | {ledger:.1e} mol |"]
    lines += [f"| across the reformer R_e, {e} at the end | {v:.4g} mol |"
              for e, v in s["reformer residual [mol]"].items()]
    lines += [f"| across the reformer, peak of R_e / atoms fed, {e} | {v:.3f} |"
              for e, v in s["reformer residual peak fraction [-]"].items()]
    lines += ["", "The downstream balances close to rounding because every connecting flow is a tick mean and every "
              "totaliser advances by the same means. The residual across the reformer does not close in "
              "transients and is not forced to: garcia2012 advects the total molar flow as a front, so a feed step "
              "reaches the outlet only after the transport delay, as if gas were stored "
              "(docs/studies/ethanol_bicycle.md §3).", ""]
    lines += _sweep_lines(runs, summary)
    lines += ["", "## Cost of a ride", "",
              f"Chain ride of {setup.duration:g} s: {s['simulation wall time [s]']:.2f} s wall "
              f"({s['simulation CPU time [s]']:.2f} s CPU), warm; the pure-hydrogen bicycle over the same time: "
              f"{s['pure-hydrogen bicycle wall time [s]']:.2f} s ({s['pure-hydrogen bicycle CPU time [s]']:.2f} s "
              f"CPU): ratio {s['ride cost ratio [-]']:.2f} (CPU {s['ride CPU ratio [-]']:.2f}). The buffer sweep: "
              f"{s['sweep designs']} designs in {s['sweep wall time [s]']:.1f} s wall, compilation included.", ""]
    return "\n".join(lines)


def _sweep_lines(runs, summary) -> list[str]:
    tables, mins = runs["sweep"], runs["minimum"]["per tuning"]
    sps = sorted({float(v) for t in tables.values() for v in t["setpoint [bar]"]})
    lines = ["## The buffer sweep", "",
             "Smallest buffer volume [L] whose assist derate never acts (the stack is never starved), per reformer "
             "tuning and pressure set-point ('–': none in the grid):", "",
             "| tuning | gains (K_p1, K_i1, K_p2, K_i2) | " + " | ".join(f"{sp:g} bar" for sp in sps) + " |",
             "|---|---|" + "---|" * len(sps)]
    for name, per in mins.items():
        g = ", ".join(fmt_number(x, 3) for x in runs["tunings"][name])
        cells = ["–" if per.get(sp) is None else f"{per[sp]:g}" for sp in sps]
        lines.append(f"| {name} | {g} | " + " | ".join(cells) + " |")
    v = summary["minimum buffer volume [L]"]
    at = summary["minimum buffer volume at"]
    best = (f"**Minimum buffer volume: {v:g} L** ({at['tuning']} tuning, set-point {at['setpoint [bar]']:g} bar)."
            if v is not None else "No design of the grid avoids the derate.")
    lines += ["", best,
              f"Worst anode CO over the sweep: {summary['worst anode CO [ppm]']:.3f} ppm. A higher set-point gives "
              "the buffer more headroom above the derate band, at the price of a stronger bleed (the purge flow "
              "grows with p_B − p_amb)."]
    return lines

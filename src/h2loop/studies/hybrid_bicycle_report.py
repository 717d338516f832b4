"""Figures, comparison rows and the Markdown report of the hybrid study; :data:`FIGURES` declares every file
it draws, with the caption the report page shows under it."""

from __future__ import annotations

import numpy as np

from .comparison import Row, fmt_number
from .hybrid_bicycle_analysis import CAP, CELLS, M, answer_text, pareto_front
from .hybrid_bicycle_runs import EMS, GRIDS

__all__ = ["FIGURES", "CAUSES", "rows", "figure_pareto", "figure_maps", "figure_ramps", "report_text"]

COLORS = {"thermostat": "tab:red", "follower": "tab:blue", "fuzzy": "tab:orange", "ecms": "tab:green"}
FIGURES = {
    "pareto_h2_cells.png": "Hydrogen per km against stack size on route R1 at 10.19 m/s: every design that rides "
                           "the route (dots, by energy manager; raw on the left, SOC-corrected on the right), "
                           "their Pareto front (black line) and the stack-only e-bike (crosses: those that hold "
                           "the speed; open circles: those that fall behind).",
    "maps_R1.png": "Route R1, stack cells × battery capacity, one column per energy manager: SOC-corrected "
                   "hydrogen [g/km] (top, blank where the design does not ride), final SOC deviation (middle) "
                   "and time above the 250 W rating [s] (bottom).",
    "ramps_R1.png": "Route R1 with the 8 Ah pack, against stack size, by energy manager: RMS and 95th-percentile "
                    "stack power ramp over the EMS ticks [W/s], final SOC deviation and time above the 250 W "
                    "rating [s].",
}
"""Every figure the study writes (file name → caption)."""
CAUSES = {
    "estimate": "the reference number is a quasi-static hand estimate from segment means (docs/studies/"
                "hybrid_bicycle.md §3), not a test value",
    "by time": "the reference stack-only speeds are those of the 120 s time staircase; the study rides the "
               "same grades by distance",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`)."""


def _pick(df, route, ems, k, q, metric):
    d = df[(df["route"] == route) & (df["ems"] == ems) & (df[CELLS] == k) & (df[CAP] == q)
           & (df["status"] == "ok")]
    return float(d.iloc[0][M(metric)]) if len(d) else None


def rows(pub: dict, df, bases: dict) -> list[Row]:
    """The spec's reference numbers (``hybrid_bicycle_published.toml``) beside the study's (``bases``: the
    stack-only baselines by route)."""
    out = []
    for key, p in pub.items():
        parts = key.split("_")
        k = float(parts[2][1:])
        if parts[0] == "base":
            b = bases.get(parts[1], {}).get(k)
            metric = "hydrogen [g/km]" if parts[3] == "h2" else "min speed after 200 m [m/s]"
            value = b[metric] if b else None
            cause = "by time" if parts[3] != "h2" else ("" if parts[1] == "R1" else "estimate")
        else:
            q = float(parts[3][1:]) if parts[3].startswith("q") else 8.0
            metric = "SOC-corrected hydrogen [g/km]" if parts[-1] == "h2c" else "hydrogen [g/km]"
            ems = {"fol": "follower", "th": "thermostat"}[parts[0]]
            value, cause = _pick(df, parts[1], ems, k, q, metric), "estimate"
        if value is None:
            cause = "not run"
        out.append(Row(p["quantity"], p["unit"], p["value"], value, p["source"], p.get("note", ""), cause))
    return out


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_pareto(df, base: dict, path):
    """:data:`FIGURES` ``pareto_h2_cells.png``."""
    plt = _plt()
    d = df[(df["route"] == "R1")]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, metric in zip(axes, ("hydrogen [g/km]", "SOC-corrected hydrogen [g/km]"), strict=True):
        for ems in EMS:
            e = d[(d["ems"] == ems) & d["rides"]]
            ax.plot(e[CELLS], e[M(metric)], ".", ms=3, alpha=0.5, color=COLORS[ems], label=ems)
        front = pareto_front(d, metric)
        ax.plot(front[CELLS], front[M(metric)], "k-", lw=1.2, label="Pareto front")
        ks = sorted(base)
        rides = [k for k in ks if base[k]["ride feasible"]]
        falls = [k for k in ks if not base[k]["ride feasible"]]
        ax.plot(rides, [base[k]["hydrogen [g/km]"] for k in rides], "kx", ms=7, label="stack only, holds 10.19 m/s")
        ax.plot(falls, [base[k]["hydrogen [g/km]"] for k in falls], "o", mfc="none", mec="k", ms=6,
                label="stack only, falls behind")
        ax.set_xlabel("stack cells k")
        ax.set_title(metric, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("g/km")
    axes[0].legend(fontsize=7)
    fig.suptitle("Route R1 (flat, 1.7 %, 2.6 %) at 10.19 m/s")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def figure_maps(df, path):
    """:data:`FIGURES` ``maps_R1.png``."""
    plt = _plt()
    d = df[(df["route"] == "R1") & (df["status"] == "ok")]
    ks, qs = sorted(set(d[CELLS])), sorted(set(d[CAP]))
    what = (("SOC-corrected hydrogen [g/km]", "viridis", True), ("SOC change [-]", "coolwarm", False),
            ("time above rating [s]", "magma", False))
    fig, axes = plt.subplots(3, len(EMS), figsize=(3.2 * len(EMS), 8), squeeze=False)
    for j, ems in enumerate(EMS):
        e = d[d["ems"] == ems]
        for i, (metric, cmap, only_rides) in enumerate(what):
            grid = np.full((len(qs), len(ks)), np.nan)
            for _, r in e.iterrows():
                if not only_rides or r["rides"]:
                    grid[qs.index(r[CAP]), ks.index(r[CELLS])] = r[M(metric)]
            ax = axes[i, j]
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap=cmap,
                           extent=(ks[0] - 0.5, ks[-1] + 0.5, qs[0] - 0.5, qs[-1] + 0.5))
            fig.colorbar(im, ax=ax, fraction=0.046)
            ax.set_title(f"{ems}: {metric}", fontsize=8)
            ax.set_xlabel("stack cells k", fontsize=8)
            ax.set_ylabel("capacity [A h]", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def figure_ramps(df, path, capacity: float = 8.0):
    """:data:`FIGURES` ``ramps_R1.png``."""
    plt = _plt()
    d = df[(df["route"] == "R1") & (df["status"] == "ok") & (df[CAP] == capacity)].sort_values(CELLS)
    what = ("RMS stack ramp [W/s]", "p95 stack ramp [W/s]", "SOC change [-]", "time above rating [s]")
    fig, axes = plt.subplots(1, len(what), figsize=(14, 3.4))
    for ax, metric in zip(axes, what, strict=True):
        for ems in EMS:
            e = d[d["ems"] == ems]
            if len(e):
                ax.plot(e[CELLS], e[M(metric)], "o-", ms=3, color=COLORS[ems], label=ems)
        ax.set_title(metric, fontsize=9)
        ax.set_xlabel("stack cells k")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Route R1, {capacity:g} Ah")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _ems_table(df, route):
    """Per energy manager on ``route``: designs, riding designs, and ranges of the main metrics."""
    lines = ["| energy manager | designs | ride | charge sustained | H2 [g/km] | SOC-corrected [g/km] | "
             "ΔSOC | max ramp [W/s] | RMS ramp [W/s] | p95 ramp [W/s] | at ramp limit | time > 250 W [s] |",
             "|" + "---|" * 12]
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
        lines.append(f"| {ems} | {len(e)} | {int(e['rides'].sum())} | {sustained} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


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


def _baseline_table(bases: dict) -> str:
    lines = ["| route | cells | H2 [g/km] | lowest speed after 200 m [m/s] | holds 10.19 m/s |",
             "|---|---|---|---|---|"]
    for route, base in bases.items():
        for k, v in sorted(base.items()):
            lines.append(f"| {route} | {k:g} | {fmt_number(v['hydrogen [g/km]'])} | "
                         f"{fmt_number(v['min speed after 200 m [m/s]'])} | {'yes' if v['ride feasible'] else 'no'} |")
    return "\n".join(lines)


def report_text(df, bases: dict, answers: list[dict], info: dict, residual: float, table: str, quick: bool) -> str:
    """The study's report (Markdown)."""
    n = sum(v["designs"] for v in info.values())
    grids = {r: GRIDS[(quick, r)] for r in ("R1", "R2") if (quick, r) in GRIDS}
    grid_text = "; ".join(f"{r}: k ∈ {{{_axis(g[0])}}} × Q ∈ {{{_axis(g[1])}}} Ah" for r, g in grids.items())
    parts = [
        "# Hybrid bicycle: can a smaller stack with a battery ride the hung2020 slopes?",
        "",
        "Method: docs/studies/hybrid_bicycle.md §1 and §2. The fuel-cell + battery bicycle (stack → buck-boost "
        "DC/DC → 36 V battery bus → hub motor) rides the reference routes by distance at 10.19 m/s (RK4, 1 ms; "
        "10 ms ticks; EMS at 10 Hz). "
        f"{n} designs through `h2loop sweep`, one sweep per energy manager and route ({grid_text}); the sweep "
        "files are in `sweeps/` and re-run with `h2loop sweep`." + (" Reduced run (--quick)." if quick else ""),
        "",
        "## Answer",
        "",
        *[answer_text(a, 10.19) for a in answers],
        "",
        f"Energy balance (stack + battery chemical energy against motor input + converter and battery losses, "
        f"relative): largest residual over all designs {residual:.2e} (≤ 1e-6 required).",
        "",
        "## Designs by energy manager",
        "",
        *[f"Route {r}:\n\n{_ems_table(df, r)}\n" for r in grids],
        "A design *rides* when it finishes, keeps v ≥ 0.97 v_ref after 200 m and keeps SOC in [0, 1]; it "
        "sustains the charge when |ΔSOC| ≤ 0.01. SOC-corrected hydrogen is undefined (left out) where the stack "
        "delivered less than 1 J (thermostat never on). Ramp statistics are over the EMS ticks, "
        "r_m = (P_m − P_{m−1})/T_e; time > 250 W is the shaft power above the pedelec rating.",
        "",
        "## Stack-only baseline (the e-bike, PI speed control, same routes by distance)",
        "",
        _baseline_table(bases),
        "",
        "## Findings",
        "",
        *[f"- {f}" for f in _findings(df)],
        "",
        "## Published versus reproduced",
        "",
        "The reference numbers of docs/studies/hybrid_bicycle.md §3: the stack-only e-bike by distance from an "
        "independent implementation and the quasi-static estimates of the design specification, which are not "
        "test values.",
        "",
        table,
        "",
        "## Figures",
        "",
        *[f"![{c}]({name})" for name, c in FIGURES.items()],
        "",
    ]
    return "\n".join(parts)

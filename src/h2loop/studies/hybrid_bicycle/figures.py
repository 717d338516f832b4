"""The hybrid study's figures (matplotlib without pyplot: the user's backend is left alone); :data:`FIGURES`
declares every file it draws, with the caption the report page shows under it."""

from __future__ import annotations

import numpy as np

from ..report import Figure
from .analysis import CAP, CELLS, M, pareto_front
from .cases import EMS

__all__ = ["FIGURES", "write_figures", "figure_pareto", "figure_maps", "figure_ramps"]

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
def _plt():
    from ...plot import headless

    return headless


def write_figures(df, bases, d) -> tuple[Figure, ...]:
    """Every figure of :data:`FIGURES` from the designs table ``df`` and the stack-only baselines ``bases``."""
    paths = [figure_pareto(df, bases["R1"], d / "pareto_h2_cells.png"), figure_maps(df, d / "maps_R1.png"),
             figure_ramps(df, d / "ramps_R1.png")]
    return tuple(Figure(p.name, FIGURES[p.name]) for p in paths)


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

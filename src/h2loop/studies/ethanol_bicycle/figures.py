"""The figures of the ethanol-chain study (matplotlib, Agg, written atomically); :data:`FIGURES` declares them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..hung2020.figures import _plt, _save
from ..report import Figure

__all__ = ["write_figures", "FIGURES", "fig_ride", "fig_co", "fig_buffer_map", "dry_ppm"]

FIGURES = {
    "chain_ride.png": "The chain on the staircase: (a) buffer pressure with its set-point and the derate band "
                      "(1.3-1.5 bar); (b) reformer H2 (1 s means), its set-point from the buffer-pressure PI "
                      "and the stack's H2 uptake; (c) the reformer moves, ethanol and water feed; (d) speed and "
                      "the assist derate s_p.",
    "chain_co.png": "CO along the chain (log scale): at the reformer outlet and after the PrOx (ppm of the dry "
                    "gas), and in the anode (ppm of the wet anode gas); the stack's tolerance limit dashed.",
    "chain_buffer_map.png": "The buffer-size map: lowest buffer pressure over the ride for each buffer volume and "
                            "pressure set-point, one panel per reformer tuning; circles mark the designs whose "
                            "assist derate never acts (the stack is never starved).",
}
"""Every figure the study writes (file name → caption), in the order of the report."""


def dry_ppm(c) -> np.ndarray:
    """Reformer-outlet CO [ppm of the dry gas] of the logged outlet flows."""
    dry = sum(np.asarray(c[f"reformer {s} [mol/s]"]) for s in ("H2", "CO", "CO2", "CH4", "EtOH", "AcH"))
    return 1e6 * np.asarray(c["reformer CO [mol/s]"]) / dry


def fig_ride(c, p_set, derate, path) -> Path:
    """Buffer pressure, reformer H2 and its set-point, the feeds, speed and derate over the ride."""
    plt = _plt()
    t = np.asarray(c["time [s]"])
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    ax[0].plot(t, c["buffer pressure [bar]"], lw=1.0, label="p_B")
    ax[0].axhline(p_set, color="k", ls=":", lw=0.8, label="set-point")
    ax[0].axhspan(derate[0], derate[1], color="tab:red", alpha=0.12, label="derate band")
    ax[0].set_ylabel("buffer pressure [bar]")
    ax[1].plot(t, 1e3 * np.asarray(c["reformer H2 [mol/s]"]), lw=1.0, label="reformer H2")
    ax[1].plot(t, 1e3 * np.asarray(c["H2 setpoint [mol/s]"]), lw=0.8, ls="--", label="H2 set-point")
    ax[1].plot(t, 1e3 * np.asarray(c["stack H2 [mol/s]"]), lw=0.8, label="stack uptake")
    ax[1].set_ylabel("H2 [mmol/s]")
    ax[2].plot(t, 1e3 * np.asarray(c["ethanol feed [mol/s]"]), lw=1.0, label="ethanol feed")
    ax[2].plot(t, 1e3 * np.asarray(c["water feed [mol/s]"]) / 5.0, lw=1.0, label="water feed / 5")
    ax[2].set_ylabel("feed [mmol/s]")
    ax[3].plot(t, c["speed [m/s]"], lw=1.0, label="speed [m/s]")
    ax[3].plot(t, 10.0 * np.asarray(c["PAS derate [-]"]), lw=0.8, label="10 × derate s_p")
    ax[3].set_ylabel("speed, derate")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="lower right")
    fig.suptitle("Ethanol-to-wheel chain: buffer and reformer over the ride")
    return _save(fig, path)


def fig_co(c, tolerance, path) -> Path:
    """CO at the reformer outlet, after the PrOx and in the anode."""
    plt = _plt()
    t = np.asarray(c["time [s]"])
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.semilogy(t[1:], dry_ppm(c)[1:], lw=1.0, label="reformer outlet [ppm dry]")
    ax.semilogy(t, np.maximum(np.asarray(c["PrOx CO [ppm dry]"]), 1e-6), lw=1.0, label="after PrOx [ppm dry]")
    ax.semilogy(t, np.maximum(np.asarray(c["anode CO [ppm]"]), 1e-6), lw=1.0, label="anode [ppm]")
    ax.axhline(tolerance, color="k", ls="--", lw=0.8, label=f"stack tolerance {tolerance:g} ppm")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("CO [ppm]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("CO along the chain")
    return _save(fig, path)


def fig_buffer_map(tables: dict, path) -> Path:
    """Lowest buffer pressure over volume × set-point, one panel per tuning; never-starved designs circled."""
    plt = _plt()
    n = len(tables)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4), squeeze=False, sharey=True)
    lo = min(np.nanmin(t["min buffer pressure [bar]"]) for t in tables.values())
    hi = max(np.nanmax(t["min buffer pressure [bar]"]) for t in tables.values())
    for ax, (name, t) in zip(axes[0], tables.items(), strict=True):
        v, sp, pm = t["volume [L]"], t["setpoint [bar]"], t["min buffer pressure [bar]"]
        sc = ax.scatter(v, sp, c=pm, s=90, marker="s", cmap="viridis", vmin=lo, vmax=hi)
        ok = (t["derate time [s]"] == 0.0) & (t["status"] == "ok")
        ax.scatter(v[ok], sp[ok], s=30, facecolors="none", edgecolors="w", linewidths=1.2)
        ax.set_xscale("log")
        ax.set_xlabel("buffer volume [L]")
        ax.set_title(f"{name} tuning", fontsize=10)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("pressure set-point [bar]")
    fig.colorbar(sc, ax=axes[0].tolist(), label="lowest buffer pressure [bar]")
    fig.suptitle("Buffer-size map (circles: the assist derate never acts)")
    return _save(fig, path)


def write_figures(res, d: Path) -> tuple[Figure, ...]:
    """The ride, the CO along the chain and the buffer map of the study's :class:`~.study.Results` ``res``."""
    c, ps = res.stair.trajectory.columns, res.params
    paths = [fig_ride(c, ps["controller.buffer.pressure_setpoint"], ps["controller.pas.derate_pressures"],
                      d / "chain_ride.png"),
             fig_co(c, ps["plant.stack.co_tolerance"], d / "chain_co.png"),
             fig_buffer_map(res.sweep, d / "chain_buffer_map.png")]
    return tuple(Figure(p.name, FIGURES[p.name]) for p in paths)

"""Figures 5-7 of Maghfiroh et al. (2020) and the Pareto figure, regenerated; :data:`FIGURES` declares every
file the study writes, with the caption the report page shows under it."""

from __future__ import annotations

import numpy as np

from ...systems.conveyor import REFERENCE
from ..report import Figure
from . import pareto

__all__ = ["write_figures", "figure_profiles", "FIGURES", "declared_figures"]

NAMES = {"pid": "PID", "fuzzy_pid": "Hybrid fuzzy-PID", "lqr": "LQR"}
TITLES = {"nl100": "no-load 100 rpm", "nl200": "no-load 200 rpm", "ld100": "loaded 100 rpm",
          "ld200": "loaded 200 rpm", "var": "speed variation"}
COLORS = {"pid": "tab:blue", "fuzzy_pid": "tab:orange", "lqr": "tab:green"}
_ROWS = "speed with its set point (left), cumulative energy ∫u·i dt (middle) and cumulative ISE ∫e² dt (right)"
FIGURES = {
    "fig5_noload.png": f"Fig. 5: no-load tests at 100 rpm (top) and 200 rpm (bottom), PID, hybrid fuzzy-PID and "
                       f"LQR on the simulated conveyor: {_ROWS}.",
    "fig6_loaded.png": f"Fig. 6: loaded tests at 100 rpm (top) and 200 rpm (bottom), loads of 2, 2.75 and 3 kg "
                       f"added at 25, 35 and 45 s: {_ROWS}.",
    "fig7_speed_variation.png": f"Fig. 7: speed variation 70 → 120 → 200 rpm (steps at 20 and 40 s): {_ROWS}.",
    "pareto_ise_energy.png": "Beyond the paper: ISE against energy on the speed-variation test for every design "
                             "of the three families (PID Kp × Ki, LQR weights q1 × q2, fuzzy-PID scalings), the "
                             "joint Pareto front (black line) and the study's three designs (stars).",
}
"""Every figure the study writes (file name → caption), in the order of the report."""


def declared_figures(quick: bool = False) -> dict:
    """The figures ``reproduce(quick=quick)`` writes: the same set in both modes (quick: a smaller sweep)."""
    return dict(FIGURES)


def figure_profiles(trajs, tests, title, path):
    """Speed, cumulative energy and cumulative ISE profiles (the layout of the paper's Fig. 5-7)."""
    from ...plot import headless as plt

    fig, axes = plt.subplots(len(tests), 3, figsize=(12, 3.2 * len(tests)), squeeze=False)
    for row, test in zip(axes, tests, strict=False):
        for kind, tr in trajs[test].items():
            t, y, r = tr.t, tr["speed [rpm]"], tr[REFERENCE]
            e2 = (r - y) ** 2
            cum_ise = np.concatenate([[0.0], np.cumsum(0.5 * (e2[1:] + e2[:-1]) * np.diff(t))])
            row[0].plot(t, y, color=COLORS[kind], label=NAMES[kind])
            row[1].plot(t, tr["energy [J]"], color=COLORS[kind], label=NAMES[kind])
            row[2].plot(t, cum_ise, color=COLORS[kind], label=NAMES[kind])
        row[0].plot(t, r, "k--", lw=0.8, label="set point")
        row[0].set_ylabel("speed [rpm]")
        row[1].set_ylabel("energy [J]")
        row[2].set_ylabel("ISE [rpm² s]")
        for ax, what in zip(row, ("speed", "energy", "ISE"), strict=False):
            ax.set_title(f"{TITLES[test]}: {what}", fontsize=9)
            ax.set_xlabel("time [s]")
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_figures(res, d) -> tuple[Figure, ...]:
    """Figs. 5-7 and the Pareto figure of the study's :class:`~.study.Results` ``res``, written into ``d``."""
    trajs = res.trajectories
    paths = [figure_profiles(trajs, ["nl100", "nl200"], "Fig. 5: no-load test", d / "fig5_noload.png"),
             figure_profiles(trajs, ["ld100", "ld200"], "Fig. 6: loaded test", d / "fig6_loaded.png"),
             figure_profiles(trajs, ["var"], "Fig. 7: speed variation", d / "fig7_speed_variation.png")]
    points = {k: (m.energy, m.ise) for k, m in res.metrics["var"].items()}
    paths.append(pareto.plot_front(res.fronts, points, d / "pareto_ise_energy.png"))
    return tuple(Figure(p.name, FIGURES[p.name]) for p in paths)

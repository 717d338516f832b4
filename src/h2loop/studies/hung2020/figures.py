"""The figures of Hung & Lim (2020) regenerated from h2loop runs: Figs. 3-10 as PNG (matplotlib, Agg).

Each function takes batched trajectories (a leading design axis) and the labels of the designs and writes
one PNG atomically; it returns the path. :data:`FIGURES` declares every file the study writes, with the caption
the report page shows under it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...io.atomic import atomic_path
from ...models import pem_stack as pem
from ..report import Figure

__all__ = ["write_figures", "fig_rider_mass", "fig_time_series", "fig_force", "fig_motion", "fig_slope",
           "fig_polarization", "crank_cycles", "FIGURES", "declared_figures"]

_CELLS = "k = 10, 20, 30 and 40 cells (10 and 40 in the reduced run) at 1.5 bar, flat road, no speed control"
_PRESSURES = ("hydrogen pressures 1.0 to 3.5 bar (1.0 and 3.5 in the reduced run) at k = 40 cells, flat road, "
              "no speed control")
_FORCE = ("The force follows the pedal stroke (|cos θ| of the crank), so it is drawn as its mean over each half "
          "crank turn, with the range within the turn shaded for the first and last design; panel (b) shows each "
          "mean minus that of the first design, where curves too close to tell apart in (a) separate.")
FIGURES = {
    "fig03_rider_mass.png": "Fig. 3: distance (a) and velocity (b) over time on human power only (motor "
                            "unpowered), for rider masses 55 to 95 kg with the pedal force scaled by the mass.",
    "fig04_cells_power.png": f"Fig. 4: stack power over time for {_CELLS}.",
    "fig05_cells_force.png": f"Fig. 5: propulsion force over time for {_CELLS}. {_FORCE}",
    "fig06_cells_motion.png": f"Fig. 6: distance (a) and velocity (b) over time for {_CELLS}.",
    "fig07_pressure_power.png": f"Fig. 7: stack power over time for {_PRESSURES}.",
    "fig08_pressure_force.png": f"Fig. 8: propulsion force over time for {_PRESSURES}. {_FORCE}",
    "fig09_pressure_motion.png": f"Fig. 9: distance (a) and velocity (b) over time for {_PRESSURES}.",
    "fig10_slope.png": "Fig. 10: the grade staircase 0 → 1.7 % (from 40 s) → 2.6 % (from 80 s) without and "
                       "with PI speed control: grade, velocity, distance, stack power, air and fuel consumption "
                       "(powers and flows as 1 s running means, which hide the pedalling ripple).",
    "stack_polarization.png": "The PEM stack of the parameter set (eqs. 15-19): cell voltage (solid) and power "
                              "density (dashed) against current density at 1.0 and 3.5 bar hydrogen pressure.",
}
"""Every figure the study writes (file name → caption), in the order of the report."""


def declared_figures(quick: bool = False) -> dict:
    """The figures ``reproduce(quick=quick)`` writes: the same set in both modes."""
    return dict(FIGURES)


def write_figures(res, ps, d: Path) -> tuple[Figure, ...]:
    """Write every figure of :data:`FIGURES` from the study's results ``res`` into ``d``."""
    paths = [fig_rider_mass(res.rider.trajectory, res.rider.labels, d / "fig03_rider_mass.png")]
    for fam, first, what in ((res.cells, 4, "number of cells"), (res.pressure, 7, "hydrogen pressure")):
        tr, lab, name = fam.trajectory, fam.labels, fam.name  # Figs. 4-6, 7-9: power, force, distance, velocity
        paths.append(fig_time_series(tr, "stack power [W]", lab, d / f"fig{first:02d}_{name}_power.png",
                                     f"Fig. {first}: stack power, {what}", "stack power [W]"))
        paths.append(fig_force(tr, lab, d / f"fig{first + 1:02d}_{name}_force.png",
                               f"Fig. {first + 1}: propulsion force, {what}"))
        paths.append(fig_motion(tr, lab, d / f"fig{first + 2:02d}_{name}_motion.png", f"Fig. {first + 2}: {what}"))
    paths.append(fig_slope(res.slope.trajectory, res.slope.labels, d / "fig10_slope.png"))
    sp = {k.split(".")[-1]: v for k, v in ps.values("plant.stack.").items()}
    curves = [pem.polarization_curve({**sp, "fuel_pressure": p}, n=300) for p in (1.0, 3.5)]
    paths.append(fig_polarization(curves, ["1.0 bar", "3.5 bar"], d / "stack_polarization.png"))
    return tuple(Figure(p.name, FIGURES[p.name]) for p in paths)


def _plt():
    from ...plot import headless

    return headless


def _save(fig, path) -> Path:
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    _plt().close(fig)
    return path


def _lines(ax, traj, column, labels, ylabel):
    t = traj["time [s]"][0]
    for i, lab in enumerate(labels):
        ax.plot(t, traj[column][i], label=lab, lw=1.1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def fig_rider_mass(traj, labels, path, title="Fig. 3: human power only, rider mass") -> Path:
    """Fig. 3: distance (a) and velocity (b) over time for the rider masses, motor unpowered."""
    return fig_motion(traj, labels, path, title)


def fig_time_series(traj, column, labels, path, title, ylabel, ylim=None) -> Path:
    """One column over time for every design (Figs. 4, 5, 7, 8)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    _lines(ax, traj, column, labels, ylabel)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_title(title)
    return _save(fig, path)


def crank_cycles(t, theta, y):
    """Per half crank turn (θ from nπ to (n+1)π, one pedal stroke): mid time, mean, min and max of ``y``.

    The last, incomplete turn is left out.
    """
    t, theta, y = (np.asarray(a, dtype=float) for a in (t, theta, y))
    k = np.floor(theta / np.pi).astype(int)
    segments = np.split(np.arange(t.size), np.flatnonzero(np.diff(k)) + 1)[:-1]
    segments = [s for s in segments if s.size >= 2]
    return tuple(np.array([f(s) for s in segments]) for f in (
        lambda s: 0.5 * (t[s[0]] + t[s[-1]]), lambda s: y[s].mean(), lambda s: y[s].min(),
        lambda s: y[s].max()))


def fig_force(traj, labels, path, title) -> Path:
    """Propulsion force per half crank turn (Figs. 5, 8): (a) means and ranges, (b) means minus the first's."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.9), layout="constrained")
    t = traj["time [s]"][0]
    cycles = [crank_cycles(t, traj["crank angle [rad]"][i], traj["propulsion force [N]"][i])
              for i in range(len(labels))]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    t0, m0 = cycles[0][0], cycles[0][1]
    for i, (lab, (tm, mean, lo, hi)) in enumerate(zip(labels, cycles, strict=True)):
        c = colors[i % len(colors)]
        axes[0].plot(tm, mean, color=c, lw=1.3, label=lab)
        if i in (0, len(labels) - 1):
            axes[0].fill_between(tm, lo, hi, color=c, alpha=0.15, lw=0)
        axes[1].plot(tm, mean - np.interp(tm, t0, m0), color=c, lw=1.3, label=lab)
    axes[0].set_ylabel("propulsion force [N]")
    axes[0].set_title("(a) mean per half crank turn; shaded: its range", fontsize=10)
    axes[1].set_ylabel(f"mean force − mean of {labels[0]} [N]")
    axes[1].set_title(f"(b) difference from {labels[0]}", fontsize=10)
    for ax in axes:
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)


def fig_motion(traj, labels, path, title) -> Path:
    """Distance (a) and velocity (b) over time for every design (Figs. 6, 9)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
    _lines(axes[0], traj, "distance [m]", labels, "distance [m]")
    _lines(axes[1], traj, "speed [m/s]", labels, "velocity [m/s]")
    axes[0].set_title("(a) distance of movement")
    axes[1].set_title("(b) velocity")
    fig.suptitle(title)
    return _save(fig, path)


def fig_slope(traj, labels, path, title="Fig. 10: slope grade 0 -> 1.7 % -> 2.6 %") -> Path:
    """Fig. 10: grade, speed, distance, stack power, air and fuel flow, without and with control."""
    plt = _plt()
    panels = [("grade [-]", "grade [%]", 100.0), ("speed [m/s]", "velocity [m/s]", 1.0),
              ("distance [m]", "distance [m]", 1.0), ("stack power [W]", "stack power [W]", 1.0),
              ("air flow [lpm]", "air consumption at λ = 1 [lpm]", 1.0),
              ("hydrogen flow [lpm]", "fuel consumption [lpm]", 1.0)]
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True, layout="constrained")
    t = traj["time [s]"][0]
    for ax, (col, ylabel, scale) in zip(axes.ravel(), panels, strict=True):
        for i, lab in enumerate(labels):
            y = traj[col][i] * scale
            if col in ("stack power [W]", "air flow [lpm]", "hydrogen flow [lpm]"):
                y = _running_mean(y, 100)  # 1 s mean hides the pedalling ripple, as the paper's plots do
            ax.plot(t, y, label=lab, lw=1.1)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 1].legend(fontsize=8)
    fig.suptitle(title + " (powers and flows: 1 s running means)")
    return _save(fig, path)


def fig_polarization(curves, labels, path, title="PEM stack of hung2020: polarisation and power") -> Path:
    """Cell voltage and power density over current density (eqs. 15-19) for several fuel pressures."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    ax2 = ax.twinx()
    for c, lab in zip(curves, labels, strict=True):
        j = c["current density [A/cm²]"]
        ax.plot(j, c["cell voltage [V]"], lw=1.2, label=f"V_cell, {lab}")
        ax2.plot(j, c["power density [W/cm²]"], lw=1.0, ls="--", label=f"power, {lab}")
    ax.set_xlabel("current density [A/cm²]")
    ax.set_ylabel("cell voltage [V]")
    ax2.set_ylabel("power density [W/cm²]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title(title)
    return _save(fig, path)


def _running_mean(y, n):
    y = np.asarray(y, dtype=float)
    if y.size < n:
        return y
    c = np.cumsum(np.concatenate([[0.0], y]))
    out = np.empty_like(y)
    out[n - 1:] = (c[n:] - c[:-n]) / n
    out[:n - 1] = c[1:n] / np.arange(1, n)
    return out

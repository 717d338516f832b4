"""The figures of Hung & Lim (2020) regenerated from h2loop runs: Figs. 3-10 as PNG (matplotlib, Agg).

Each function takes batched trajectories (a leading design axis) and the labels of the designs and writes
one PNG atomically; it returns the path.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.atomic import atomic_path

__all__ = ["fig_rider_mass", "fig_time_series", "fig_motion", "fig_slope", "fig_polarization"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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


def fig_motion(traj, labels, path, title) -> Path:
    """Distance (a) and velocity (b) over time for every design (Figs. 6, 9)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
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
              ("air flow [lpm]", "air consumption [lpm]", 1.0),
              ("hydrogen flow [lpm]", "fuel consumption [lpm]", 1.0)]
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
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

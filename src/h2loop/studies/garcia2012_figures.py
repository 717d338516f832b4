"""Figures 1-6 of García et al. (2012) regenerated on the spec model (matplotlib, PNG)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io.atomic import atomic_path  # noqa: E402

__all__ = ["outputs_figure", "inputs_figure", "op_figure"]


def _save(fig, path):
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return path


def outputs_figure(path, runs: dict, title: str):
    """F_H2 and F_CO (with references) of several runs ``{label: trajectory}``."""
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for k, (label, tr) in enumerate(runs.items()):
        ls = "-" if k == 0 else "--"
        for ax, out, refn in zip(axes, ("F_H2", "F_CO"), ("F_H2 setpoint", "F_CO setpoint"), strict=True):
            ax.plot(tr.t, np.asarray(tr[f"{out} [mol/s]"]), ls, label=label)
            if k == 0:
                ax.plot(tr.t, np.asarray(tr[f"{refn} [-]"]), "k:", lw=1, label="reference")
    axes[0].set_ylabel("F_H2 [mol/s]")
    axes[1].set_ylabel("F_CO [mol/s]")
    axes[1].set_xlabel("time [s]")
    axes[0].legend(fontsize=8)
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def inputs_figure(path, runs: dict, names, u_nom: dict, title: str):
    """The manipulated inputs in % of nominal."""
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 5), sharex=True)
    for k, (label, tr) in enumerate(runs.items()):
        for ax, n in zip(axes, names, strict=True):
            unit = "mol/s" if n.startswith("F") else "K"
            ax.plot(
                tr.t,
                100 * (np.asarray(tr[f"{n} [{unit}]"]) / u_nom[n] - 1),
                "-" if k == 0 else "--",
                label=label,
            )
            ax.set_ylabel(f"{n} [% of nominal]")
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(fontsize=8)
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def op_figure(path, runs: dict, output: str, title: str):
    """One output from several operating points, normalised by each run's initial value."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, tr in runs.items():
        y = np.asarray(tr[f"{output} [mol/s]"])
        ax.plot(tr.t, y / y[0], label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{output} / initial value [-]")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)

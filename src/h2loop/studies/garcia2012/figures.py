"""Figures 1-6 of García et al. (2012) regenerated on the study's reformer model (matplotlib, PNG);
:data:`FIGURES` declares every file the study writes, with the caption the report page shows under it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...io.atomic import atomic_path
from ...plot import headless as plt
from ...systems.reformer import STRUCTURES, column
from ..report import Figure
from .model import INPUT_NAMES

__all__ = ["outputs_figure", "inputs_figure", "op_figure", "write_figures", "FIGURES", "declared_figures"]

_RUNS = "with the published gains of Table 3 (solid) and h2loop's SIMC gains (dashed); dotted: the references"
FIGURES = {
    "fig1_structure1_outputs.png": "Fig. 1: structure 1 (F_E → F_H2, F_W → F_CO), outlet F_H2 (top) and F_CO "
                                   f"(bottom) for a +10 % CO reference step at 50 s and +10 % H2 at 400 s, {_RUNS} "
                                   "(reduced run: shorter horizon and earlier steps).",
    "fig2_structure1_inputs.png": "Fig. 2: structure 1, the manipulated ethanol and water feeds F_E and F_W in % of "
                                  "nominal during the changes of Fig. 1, Table 3 gains (solid) and SIMC gains "
                                  "(dashed).",
    "fig3_structure2_outputs.png": "Fig. 3: structure 2 (F_E → F_H2, T_F2 → F_CO), F_H2 and F_CO for +1 % CO at "
                                   f"500 s and +1 % H2 at 7200 s, {_RUNS}.",
    "fig4_structure3_outputs.png": "Fig. 4: structure 3 (F_W → F_H2, T_F2 → F_CO), F_H2 and F_CO for +10 % CO at "
                                   f"50 s and +5 % H2 at 4000 s (not reachable on this model), {_RUNS}.",
    "fig5_op_h2.png": "Fig. 5: structure 1 with Table 3 gains started from the nominal point and from OP1-OP4 "
                      "(one input 10 % above nominal): F_H2 divided by its initial value (reduced run: nominal and "
                      "OP1 only).",
    "fig6_op_co.png": "Fig. 6: as Fig. 5, for F_CO divided by its initial value.",
}
"""Every figure the study writes (file name → caption), in the order of the report."""


def declared_figures(quick: bool = False) -> dict:
    """The figures ``reproduce(quick=quick)`` writes: quick runs structure 1 only (no Figs. 3 and 4)."""
    skip = {"fig3_structure2_outputs.png", "fig4_structure3_outputs.png"} if quick else set()
    return {k: v for k, v in FIGURES.items() if k not in skip}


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
                ax.plot(tr.t, np.asarray(tr[column(refn)]), "k:", lw=1, label="reference")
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
            ax.plot(
                tr.t,
                100 * (np.asarray(tr[column(n)]) / u_nom[n] - 1),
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


def write_figures(res, d: Path) -> tuple[Figure, ...]:
    """Write the figures of :func:`declared_figures` from the study's results ``res`` into ``d``."""
    runs = res.tests.trajectories
    u_nom = dict(zip(INPUT_NAMES, res.u0, strict=True))
    paths = [
        outputs_figure(d / "fig1_structure1_outputs.png", runs[1],
                       "Fig. 1: structure 1, +10 % CO ref at 50 s, +10 % H2 ref at 400 s"),
        inputs_figure(d / "fig2_structure1_inputs.png", runs[1], STRUCTURES[1], u_nom,
                      "Fig. 2: structure 1, manipulated variables"),
    ]
    if not res.setup.quick:
        paths.append(outputs_figure(d / "fig3_structure2_outputs.png", runs[2],
                                    "Fig. 3: structure 2, +1 % CO ref at 500 s, +1 % H2 ref at 7200 s"))
        paths.append(outputs_figure(d / "fig4_structure3_outputs.png", runs[3],
                                    "Fig. 4: structure 3, +10 % CO ref at 50 s, +5 % H2 ref at 4000 s"))
    ops = res.tests.op_trajectories
    paths.append(op_figure(d / "fig5_op_h2.png", ops, "F_H2", "Fig. 5: structure 1 from OP1-OP4, F_H2"))
    paths.append(op_figure(d / "fig6_op_co.png", ops, "F_CO", "Fig. 6: structure 1 from OP1-OP4, F_CO"))
    return tuple(Figure(p.name, FIGURES[p.name]) for p in map(Path, paths))

"""``fit.png``: each matched column, measured and simulated (start and fit), and the residuals below it."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..plot.figure import figure, save

__all__ = ["fit_figure"]


def fit_figure(result, path, title: str = ""):
    """Draw the data against the fitted (and the start) simulation, residuals underneath; save to ``path``."""
    prob = result.problem
    sim = jax.jit(lambda th: (prob.simulated(th), prob.statistics(th)))  # one compilation for both
    (fitted, fit_stats), (started, start_stats) = (jax.tree_util.tree_map(np.asarray, sim(jnp.asarray(v)))
                                                   for v in (result.values, result.start))
    cols = list(prob.measured)
    n = len(cols) + (1 if prob.targets else 0)
    fig, axes = figure(2, n, figsize=(6.4 * n, 5.6), squeeze=False, gridspec_kw={"height_ratios": [3, 1]},
                       sharex="col")
    if prob.targets:
        _targets(axes[0, -1], axes[1, -1], prob.targets, start_stats, fit_stats)
    t = prob.times
    for j, col in enumerate(cols):
        ax, rax = axes[0, j], axes[1, j]
        ax.plot(t, prob.measured[col], ".", ms=3, color="0.3", label="measured")
        ax.plot(t, started[j], "--", color="tab:gray", lw=1, label="start")
        ax.plot(t, fitted[j], "-", color="tab:blue", lw=1.5, label="fitted")
        ax.set_ylabel(col)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        rax.plot(t, fitted[j] - prob.measured[col], ".", ms=2, color="tab:red")
        rax.axhline(0.0, color="0.5", lw=0.8)
        rax.set_ylabel("fitted - measured")
        rax.set_xlabel("time [s]")
        rax.grid(alpha=0.3)
    text = ", ".join(f"{k.rsplit('.', 1)[-1]} = {v:.4g}" for k, v in zip(result.keys, result.values, strict=True))
    fig.suptitle((title + "\n" if title else "") + text, fontsize=9)
    return save(fig, path, tight_layout=True)


def _targets(ax, rax, targets, start, fitted):
    """Scalar targets: each as a fraction of its value, start and fit; the relative misfit below."""
    names = list(targets)
    x = np.arange(len(names))
    value = np.array([t.value for t in targets.values()])
    ref = np.where(value != 0, np.abs(value), 1.0)
    ax.axhline(1.0, color="0.3", lw=1, label="target")
    ax.plot(x, 1 + (start - value) / ref, "x", color="tab:gray", label="start")
    ax.plot(x, 1 + (fitted - value) / ref, "o", color="tab:blue", label="fitted")
    ax.set_ylabel("statistic / target")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    rax.bar(x, (fitted - value) / ref, color="tab:red")
    rax.set_xticks(x, names, rotation=30, ha="right", fontsize=7)
    rax.set_ylabel("(fitted - target) / |target|")
    rax.grid(alpha=0.3)

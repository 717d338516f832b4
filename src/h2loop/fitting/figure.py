"""``fit.png``: each matched column, measured and simulated (start and fit), and the residuals below it."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

__all__ = ["fit_figure"]


def fit_figure(result, path, title: str = ""):
    """Draw the data against the fitted (and the start) simulation, residuals underneath; save to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    prob = result.problem
    sim = jax.jit(prob.simulated)  # one compilation for both
    fitted = np.asarray(sim(jnp.asarray(result.values)))
    started = np.asarray(sim(jnp.asarray(result.start)))
    cols = list(prob.measured)
    fig, axes = plt.subplots(2, len(cols), figsize=(6.4 * len(cols), 5.6), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 1]}, sharex="col")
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
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

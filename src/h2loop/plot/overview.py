"""The overview figure of a run: the key signals against time, one panel each."""

from __future__ import annotations

from pathlib import Path

from ..io.atomic import atomic_path

__all__ = ["overview_figure"]


def overview_figure(traj, columns=(), path=None, title: str = ""):
    """Plot ``columns`` (labels; default the first four non-time columns) of ``traj``; save to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = [c for c in columns if c in traj.columns] or [c for c in traj.names if c != "time [s]"][:4]
    fig, axes = plt.subplots(len(cols), 1, figsize=(8, 1.9 * len(cols) + 0.6), sharex=True, squeeze=False)
    for ax, c in zip(axes[:, 0], cols, strict=True):
        ax.plot(traj.t, traj[c], lw=1.2)
        ax.set_ylabel(c, fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    if path is None:
        return fig
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return Path(path)

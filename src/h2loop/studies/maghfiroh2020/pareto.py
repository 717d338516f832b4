"""Beyond seed 001: the ISE-versus-energy trade-off of the three controller families on the speed-variation
test.

Designs (each family one case of the study, its designs one vmapped batch through :func:`h2loop.sim.batch`):

- PID (parallel): a grid over ``Kp × Ki`` at the published ``Kd``;
- LQR: ``dlqr`` of eq. (1) with ``Q = diag(q1, q2)``, ``R = 1`` over a log grid, feed-forward ``N_r`` of eq.
(1);
- fuzzy-PID: the shipped FIS with a grid over its scalings ``kp_max × e_scale × p_scale``.

Every design's energy [J] and ISE [rpm² s] are kept; the Pareto front (no other design of any family has both
lower energy and lower ISE) is marked in the figure.
"""

from __future__ import annotations

import dataclasses
import itertools

import jax.numpy as jnp
import numpy as np

from ...controllers.lqr import dlqr, tracking_gain
from ...models.conveyor import IDENTIFIED_A, IDENTIFIED_B, IDENTIFIED_C
from ...sim import stack

__all__ = ["Front", "front", "pareto_mask", "plot_front", "pid_designs", "lqr_designs", "fuzzy_designs"]


def pareto_mask(energy, ise) -> np.ndarray:
    """True for the designs no other design dominates (lower or equal in both, lower in one)."""
    e, s = np.asarray(energy), np.asarray(ise)
    order = np.lexsort((s, e))
    mask = np.zeros(e.size, dtype=bool)
    best = np.inf
    for k in order:
        if s[k] < best:
            mask[k] = True
            best = s[k]
    return mask


@dataclasses.dataclass(frozen=True)
class Front:
    """One family's designs on the speed-variation test: energy [J], ISE [rpm² s] and status per design, the
    number of designs and the wall time of their batch (compilation included)."""

    energy: np.ndarray
    ise: np.ndarray
    status: np.ndarray
    designs: int
    wall_s: float


def front(run, reference: str) -> Front:
    """The :class:`Front` of a case run of the sweep (trapezoidal ∫e² dt per design)."""
    traj = run.trajectory
    e = traj[reference] - traj["speed [rpm]"]
    t = traj.t[0]
    ise = np.sum(0.5 * (e[:, 1:] ** 2 + e[:, :-1] ** 2) * np.diff(t), axis=1)
    energy = traj["energy [J]"][:, -1] - traj["energy [J]"][:, 0]
    return Front(energy, ise, np.asarray(traj.status), len(run.labels), run.wall_s)


def fuzzy_designs(base: dict, n_side: int):
    """``n_side³`` fuzzy-PID parameter sets over kp_max × e_scale × p_scale (a stacked pytree) and the
    grid."""
    grid = list(itertools.product(np.linspace(0.3, 1.2, n_side), np.geomspace(25.0, 200.0, n_side),
                                  np.geomspace(33.0, 264.0, n_side)))
    cols = np.array(grid).T
    n = len(grid)
    p = {k: jnp.broadcast_to(v, (n,)) for k, v in base.items()}
    p.update(kp_max=jnp.asarray(cols[0]), e_scale=jnp.asarray(cols[1]), p_scale=jnp.asarray(cols[2]))
    return p, grid


def pid_designs(base: dict, n_side: int):
    """``n_side²`` PID parameter sets over Kp × Ki at the published Kd (a stacked pytree) and the grid."""
    grid = list(itertools.product(np.linspace(0.05, 1.0, n_side), np.linspace(0.05, 1.0, n_side)))
    return stack([dict(base, kp=jnp.asarray(kp), ki=jnp.asarray(ki)) for kp, ki in grid]), grid


def lqr_designs(base: dict, n_side: int):
    """``n_side²`` LQR designs: ``dlqr`` of eq. (1) with Q = diag(q1, q2), R = 1, and the feed-forward N_r."""
    grid = list(itertools.product(np.geomspace(1e-4, 1e2, n_side), np.geomspace(1e-4, 1e2, n_side)))
    designs = []
    for q1, q2 in grid:
        K, _, _ = dlqr(IDENTIFIED_A, IDENTIFIED_B, np.diag([q1, q2]), [[1.0]])
        nr = tracking_gain(IDENTIFIED_A, IDENTIFIED_B, IDENTIFIED_C, K)
        designs.append(dict(base, K=jnp.asarray(K[0]), nr=jnp.asarray(nr)))
    return stack(designs), grid


def plot_front(result: dict, published_points: dict, path):
    """Scatter of all designs per family (:class:`Front` by family), the joint Pareto front, and the shipped
    designs."""
    from ...plot import headless as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    colors = {"pid": "tab:blue", "lqr": "tab:green", "fuzzy_pid": "tab:orange"}
    labels = {"pid": "PID (Kp × Ki)", "lqr": "LQR (q1 × q2, R = 1)", "fuzzy_pid": "fuzzy-PID (scalings)"}
    allE, allI = [], []
    for k, f in result.items():
        E, I, st = f.energy, f.ise, f.status
        ok = (st == 0) & np.isfinite(E) & np.isfinite(I)
        ax.scatter(E[ok], I[ok], s=6, alpha=0.35, color=colors[k], label=labels[k])
        allE.append(E[ok])
        allI.append(I[ok])
    E, I = np.concatenate(allE), np.concatenate(allI)
    m = pareto_mask(E, I)
    o = np.argsort(E[m])
    ax.plot(E[m][o], I[m][o], "k-", lw=1.2, label="Pareto front")
    for name, (e, i) in published_points.items():
        ax.plot(e, i, "*", ms=13, color=colors[name], mec="k", label=f"{name} (study setting)")
    ax.set_xlabel("energy [J]")
    ax.set_ylabel("ISE [rpm² s]")
    ax.set_yscale("log")
    ax.set_title("Speed-variation test: ISE against energy")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

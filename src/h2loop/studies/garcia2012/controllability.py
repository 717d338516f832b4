"""Section 2 of García et al. (2012): the pairing analysis (steady-state gains, RGA, CN and MRI of the pairings).

The scaled gain matrix of the steady map by central differences (h = 0.01, docs/studies/garcia2012.md §2 /
reformer spec §11), the large-signal one by +10 % forward steps, all 30 ordered pairings of two of the six
inputs ranked (:func:`h2loop.analysis.rank_pairings`), Table 1's five structures' λ11, CN and MRI, and the
closure of the C, H, O atom balances at the nominal point.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...analysis import condition_number, finite_difference_gains, mri, rank_pairings, rga
from ...systems import reformer as ref
from .model import INPUT_NAMES, OUTPUT_NAMES, Context

__all__ = ["Indices", "Controllability", "analyse"]


@dataclasses.dataclass(frozen=True)
class Indices:
    """λ11 of the RGA, the condition number and the MRI of one structure's 2 × 2 scaled gain matrix."""

    lambda11: float
    cn: float
    mri: float


@dataclasses.dataclass(frozen=True)
class Controllability:
    """The gain matrices, the ranking of the 30 pairings, Table 1's indices and the atom-balance closure."""

    G: np.ndarray
    """Scaled gains (rows F_H2, F_CO; columns the six inputs), central differences h = 0.01."""
    G_10pct: np.ndarray
    """The same by +10 % forward steps (large signal)."""
    ranking: tuple[dict, ...]
    """:func:`h2loop.analysis.rank_pairings` of ``G``, best first."""
    structures: dict[int, Indices]
    atom_closure: float
    """Largest relative C, H, O imbalance between the feed and the outlet."""


def _indices(G, names) -> Indices:
    S = G[:, [INPUT_NAMES.index(n) for n in names]]
    return Indices(float(rga(S)[0, 0]), float(condition_number(S)), float(mri(S)))


def analyse(ctx: Context) -> Controllability:
    """The pairing analysis at the nominal point of ``ctx``."""
    G = finite_difference_gains(lambda u: ctx.steady(u)[0], ctx.u0, h=0.01)
    G10 = finite_difference_gains(lambda u: ctx.steady(u)[0], ctx.u0, h=0.10, scheme="forward")
    ranking = tuple(rank_pairings(G, INPUT_NAMES, OUTPUT_NAMES))
    structures = {s: _indices(G, names) for s, names in ref.STRUCTURES.items()}
    X = ctx.plant.stage_arrays(ctx.plant.initial_state(ctx.plant.params))
    a_in = np.asarray(ctx.plant.atoms(np.array([ctx.u0[0], 0, ctx.u0[1], 0, 0, 0, 0.0])))
    closure = float(np.max(np.abs(np.asarray(ctx.plant.atoms(X[2, -1, :7])) / a_in - 1)))
    return Controllability(G, G10, ranking, structures, closure)

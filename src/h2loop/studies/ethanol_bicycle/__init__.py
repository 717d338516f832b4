"""The ethanol-to-wheel chain as a study: ethanol → reformer → condenser → PrOx → buffer → PEM stack → bicycle.

:class:`EthanolBicycle` (``h2loop study ethanol_bicycle --out DIR``) runs parameter set ``ethanol_bicycle``
(docs/models/chain.md) under its tick scheme (solver ``"cosim"``), its cases in :mod:`.cases`:

- the 1 h staircase ride and the flat ride: ethanol per km, system and wheel efficiency, the balances
  (downstream atoms, the H2 ledger, the across-reformer residual R_e) (:mod:`.rides`);
- the pure-hydrogen bicycle (hung2020) on the same route and speed loop: distance, stack energy, hydrogen, and
  the cost of a ride (warm wall time) against the chain's;
- the reformer tunings Table 3 (García et al. 2012), SIMC (the set) and optimised (SIMC refined by Nelder-Mead
  on the chain's buffer pressure and CO/H2 ratio errors);
- the buffer sweep, volume × pressure set-point × tuning, through ``h2loop sweep`` (sweep files in the study's
  folder): the smallest buffer that never starves the stack and the worst anode CO (:mod:`.sweep`).

It writes ``out_dir/ethanol_bicycle/``: ``summary.json`` (:mod:`.summary`), ``comparison.csv`` (against the
reference values of docs/studies/ethanol_bicycle.md §2, kept in ``studies/data/ethanol_bicycle_published.toml``;
:mod:`.comparison`), the figures (:mod:`.figures`), ``report.md`` (:mod:`.report`) and the sweeps. ``quick``
runs a 240 s ride, 5 optimisation rides of 240 s and a 130 s sweep of 12 designs (no flat ride).
"""

from __future__ import annotations

from ..base import StudyResult
from .cases import FULL, QUICK, Setup
from .figures import FIGURES
from .study import EthanolBicycle, Results

__all__ = ["EthanolBicycle", "Results", "Setup", "FULL", "QUICK", "declared_figures", "reproduce"]


def declared_figures(quick: bool = False) -> dict:
    """The figures ``reproduce(quick=quick)`` writes: the same set in both modes."""
    return dict(FIGURES)


def reproduce(out_dir, quick: bool = False, progress=None) -> StudyResult:
    """Run the study into ``out_dir/ethanol_bicycle`` (``quick``: reduced runs for tests and the demo)."""
    return EthanolBicycle(quick).reproduce(out_dir, progress)

"""The hybrid study (hybrid.md §8): can a 20-35-cell stack plus a battery ride the hung2020 slopes at
10.19 m/s that the stack-only bicycle needs 35-40 cells for, and at what hydrogen per km?

:class:`HybridBicycle` sweeps stack cells × battery capacity × energy manager (thermostat, follower, fuzzy,
ECMS) on the reference routes, each energy manager and route one ``h2loop sweep`` (:mod:`.cases`): R1 on every
cell count 20-40 × 4-16 Ah (1092 designs), R2 (four laps of the hills) on the spec's 5 × 3 grid (60 designs);
the stack-only e-bike at the same stack sizes on the same routes by distance is the baseline. It reports
hydrogen g/km (raw and SOC-corrected), final SOC deviation, stack power ramp statistics, time above the motor
rating, the Pareto front of hydrogen per km against stack size and the answer (:mod:`.analysis`,
:mod:`.report`, :mod:`.figures`). ``quick``: R1 only, the follower at k = 20 and 40 with 8 Ah (2 designs),
baseline at the same two stacks.

``summary.json`` carries ``"energy balance residual [-]"``: the largest residual of the energy closure
``E_fc + E_bch = E_md + (1 − η_fc) E_fc + E_bl`` over every design, relative to ``max(E_fc + |E_bch|, 1 J)``.
"""

from __future__ import annotations

from ..base import StudyResult
from .figures import FIGURES
from .study import HybridBicycle, Results

__all__ = ["HybridBicycle", "Results", "declared_figures", "reproduce"]


def declared_figures(quick: bool = False) -> dict:
    """The figures ``reproduce(quick=quick)`` writes (the same in both modes)."""
    return dict(FIGURES)


def reproduce(out_dir, quick: bool = False, progress=None) -> StudyResult:
    """Run the study into ``out_dir/hybrid_bicycle``; write the sweeps, comparison.csv, report.md, summary.json
    and the figures."""
    return HybridBicycle(quick).reproduce(out_dir, progress)

"""Seed 001 as code: Maghfiroh et al. (2020), PID vs LQR vs hybrid fuzzy-PID on a DC-motor conveyor.

:class:`Maghfiroh2020` runs the paper's five hardware tests in simulation, each with the three controllers
(:mod:`.cases`; no-load 100/200 rpm: Table 1, Fig. 5; loaded 100/200 rpm with staged loads of 2, 2.75, 3 kg:
Table 2, Fig. 6; speed variation 70 → 120 → 200 rpm: Table 3, Fig. 7), measures them (:mod:`.metrics`),
derives Table 4 (fuzzy-PID against PID, :mod:`.comparison`), checks the paper's claims and finds the LQR
weights of the published gain (:mod:`.report`), and adds the ISE-versus-energy Pareto front over PID gains,
LQR weights and fuzzy scalings (:mod:`.pareto`). It writes ``out_dir/maghfiroh2020/``: ``comparison.csv``,
``report.md``, ``summary.json`` and Figs. 5-7 with the Pareto figure (:mod:`.figures`).
"""

from __future__ import annotations

from ..base import StudyResult
from .cases import DURATION, KINDS, LOAD_TIMES, TESTS, scenario
from .study import Maghfiroh2020, Results

__all__ = ["Maghfiroh2020", "Results", "TESTS", "KINDS", "LOAD_TIMES", "DURATION", "scenario", "reproduce"]


def reproduce(out_dir, quick: bool = False, progress=None) -> StudyResult:
    """Reproduce the study into ``out_dir/maghfiroh2020`` (``quick``: a smaller Pareto sweep)."""
    return Maghfiroh2020(quick).reproduce(out_dir, progress)

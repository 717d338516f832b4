"""Hung & Lim (2020): the fuel-cell pedal-assist bicycle, its design sweeps and the slope test, reproduced.

:class:`Hung2020` runs parameter set ``hung2020`` (the reference specification's complete model) through the
paper's scenarios, each family one case run as one vmapped batch (:mod:`.cases`, by section of the paper),
compares every number of ``studies/data/hung2020_published.toml`` with the value it names
(:mod:`.comparison`), checks the published numbers against physics (:mod:`.consistency`), regenerates
Figs. 3-10 (:mod:`.figures`) and writes ``out_dir/hung2020/``: ``comparison.csv``, the figures and
``report.md`` (:mod:`.report`), with the reference values of an independent implementation
(docs/studies/hung2020.md §3) in full runs.
"""

from __future__ import annotations

from ..base import StudyResult
from .cases import FULL, QUICK, Setup
from .study import Family, Hung2020, Results

__all__ = ["Hung2020", "Results", "Family", "Setup", "FULL", "QUICK", "reproduce"]


COMPARE_WITH = ("hung2020_fit",)
"""The sets shown beside hung2020 by default: ``hung2020_fit``, the bicycle fitted within physical bounds to the
paper's Figs. 4-10 (``examples/fit/hung2020_fit.toml``, docs/fitting.md): how close a physically consistent
model gets to each published number."""


def reproduce(out_dir, quick: bool = False, progress=None, compare_with: tuple[str, ...] = COMPARE_WITH
              ) -> StudyResult:
    """Reproduce the study into ``out_dir/hung2020`` (``quick``: 20 s runs, fewer designs, for tests).

    ``compare_with``: further parameter sets (default :data:`COMPARE_WITH`), each run through the same cases and
    shown as one more column of the comparison.
    """
    return Hung2020(quick, compare_with).reproduce(out_dir, progress)

"""Each seed paper as code, and h2loop's own studies (the ethanol chain): scenarios, comparison, report.

A study is a :class:`Study` (:mod:`.base`): declared :class:`Case` objects run through the library, typed
results, published numbers as data (:class:`Published`, :mod:`.published`) and one :class:`Report` rendered to
``report.md`` and the HTML page (:mod:`.report`). Each study package defines
``reproduce(out_dir, quick=False, progress=None)`` writing ``out_dir/<study>/comparison.csv``, ``report.md``
and the figures and returning a :class:`StudyResult`. ``quick=True`` runs the reduced version used by the
tests.
"""

from __future__ import annotations

import importlib

from ..core.errors import UnknownNameError
from .base import Study as Study
from .base import StudyResult as StudyResult
from .case import Case as Case
from .case import CaseRun as CaseRun
from .published import NotComputed as NotComputed
from .published import Published as Published
from .report import Comparison as Comparison
from .report import Figure as Figure
from .report import Items as Items
from .report import Paragraph as Paragraph
from .report import Report as Report
from .report import Section as Section
from .report import Table as Table
from .sweep_case import Computation as Computation
from .sweep_case import SweepCase as SweepCase

STUDIES = {
    "hung2020": "h2loop.studies.hung2020",
    "maghfiroh2020": "h2loop.studies.maghfiroh2020",
    "garcia2012": "h2loop.studies.garcia2012",
    "hybrid_bicycle": "h2loop.studies.hybrid_bicycle",
    "ethanol_bicycle": "h2loop.studies.ethanol_bicycle",
}


def get_study(name: str):
    """The module of study ``name``."""
    if name not in STUDIES:
        raise UnknownNameError("study", name, list(STUDIES) + ["all"])
    return importlib.import_module(STUDIES[name])

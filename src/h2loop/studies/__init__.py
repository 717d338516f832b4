"""Each seed paper as code, and h2loop's own studies (the ethanol chain): scenarios, comparison, report.

A study module defines ``reproduce(out_dir, quick=False, progress=None) -> dict`` writing
``out_dir/<study>/comparison.csv``, ``report.md`` and the figures, and returning a summary (the rows, the
figure paths, the wall time). ``quick=True`` runs the reduced version used by the tests.
"""

from __future__ import annotations

import importlib

from ..core.errors import UnknownNameError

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

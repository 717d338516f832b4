"""García, Serra, Llorca, Riera (2012): decentralised PI control of the three-stage ethanol steam reformer.

"Design of linear controllers applied to an ethanol steam reformer for PEM fuel cell applications", on the
model of docs/models/reformer.md (parameter set ``garcia2012``), by section of the paper: the nominal point and
the pairing analysis (:mod:`.controllability`: steady-state gains, RGA, CN and MRI of all 30 pairings; Table
1), the open-loop delay and Ziegler–Nichols / SIMC tuning from simulated steps (:mod:`.tuning`; Table 3),
h2loop's optimisation tuner (:mod:`.optimise`), the set-point tests of the five structures with Table 3's and
h2loop's gains (:mod:`.setpoint`; Figs. 1-4), the steady reachability of each target on this model
(:mod:`.reachability`), 2 % disturbance steps (:mod:`.disturbance`; section 5) and structure 1 from OP1-OP4
(:mod:`.operating_points`; Figs. 5-6). Every run is a declared case (:mod:`.cases`) run through
:func:`h2loop.sim.simulate`; :mod:`.comparison` compares every number of
``studies/data/garcia2012_published.toml`` with the value it names, :mod:`.claims` checks the paper's
qualitative claims, and :mod:`.report` writes ``report.md``. ``quick=True`` runs structure 1 only, on short
horizons, with a small optimisation budget (the tests).
"""

from __future__ import annotations

from ..base import StudyResult
from .cases import FULL, QUICK, Setup
from .results import Results
from .study import Garcia2012

__all__ = ["Garcia2012", "Results", "Setup", "FULL", "QUICK", "STUDY", "reproduce"]

STUDY = "garcia2012"


def reproduce(out_dir, quick: bool = False, progress=None) -> StudyResult:
    """Reproduce the study into ``out_dir/garcia2012``: comparison.csv, report.md, the figures, summary.json."""
    return Garcia2012(quick).reproduce(out_dir, progress)

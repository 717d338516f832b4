"""What the main job runs: the seed papers in full, h2loop's own studies in their reduced form (``h2loop demo``).

Oracle: the study registry (every study has a mode; the seed papers are the three of ARCHITECTURE.md) and the
progress line's estimates, which must be looked up in each study's own mode.
"""

from rich.console import Console

from h2loop.cli.progress import Estimates, StudyProgress
from h2loop.cli.reproduce import DEMO_REDUCED, demo_modes
from h2loop.studies import STUDIES

SEEDS = ("hung2020", "maghfiroh2020", "garcia2012")


def test_demo_runs_the_seed_papers_in_full_and_the_own_studies_reduced():
    modes = demo_modes()
    assert set(modes) == set(STUDIES)
    assert all(modes[s] is False for s in SEEDS)
    assert {s for s, quick in modes.items() if quick} == set(DEMO_REDUCED) == set(STUDIES) - set(SEEDS)
    assert all(demo_modes(quick=True).values())


def test_progress_estimates_each_study_in_its_own_mode(tmp_path):
    est = Estimates(None)
    est.record("garcia2012", False, 100.0, {})
    est.record("hybrid_bicycle", True, 7.0, {})
    est.record("hybrid_bicycle", False, 900.0, {})
    p = StudyProgress(Console(file=open(tmp_path / "o.txt", "w")), ["garcia2012", "hybrid_bicycle"],
                      {"garcia2012": False, "hybrid_bicycle": True}, est)
    p.start("garcia2012")
    assert p.quick("garcia2012") is False and p.quick("hybrid_bicycle") is True
    assert 100.0 < p.remaining(p.t_study) + 1e-9 <= 107.0 + 1e-9

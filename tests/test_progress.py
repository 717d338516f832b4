"""The live progress line of `h2loop reproduce`/`demo`: elapsed time runs while a step computes, and what
remains is estimated from the last run's step times (else typical times).

Oracles: arithmetic on the recorded times (an estimate from a history written by hand) and the rendered text at
two instants.
"""

import time

from rich.console import Console

from h2loop.cli.progress import TYPICAL_S, Estimates, StudyProgress


def _progress(tmp_path, history=None):
    est = Estimates(tmp_path / "timings.json")
    for (study, quick), (total, steps) in (history or {}).items():
        est.record(study, quick, total, steps)
    return StudyProgress(Console(file=open(tmp_path / "out.txt", "w")), ["a", "b"], True, Estimates(est.path))


def test_remaining_from_the_last_run(tmp_path):
    """Oracle: last run a = 100 s with step 'x' at 40 s, b = 30 s: 10 s into 'x' leaves 100 - 40 - 10 + 30."""
    p = _progress(tmp_path, {("a", True): (100.0, {"x": 40.0}), ("b", True): (30.0, {})})
    p.start("a")
    p.update("x")
    assert abs(p.remaining(p.t_step + 10.0) - 80.0) < 1e-9
    assert p.remaining(p.t_step + 500.0) == 30.0  # overdue: the rest is the studies still to come
    p.start("b")
    assert abs(p.remaining(p.t_study + 5.0) - 25.0) < 1e-9


def test_without_history_typical_times_and_the_record(tmp_path):
    """Oracle: no history gives the typical time of each study; a finished study writes its times."""
    p = StudyProgress(Console(file=open(tmp_path / "o.txt", "w")), ["hung2020", "garcia2012"], False,
                      Estimates(tmp_path / "t.json"))
    p.start("hung2020")
    expected = TYPICAL_S[("hung2020", False)] + TYPICAL_S[("garcia2012", False)]
    assert abs(p.remaining(p.t_study) - expected) < 1e-9
    p.update("Fig. 3")
    p.finish()
    again = Estimates(tmp_path / "t.json")
    assert again.offset("hung2020", False, "Fig. 3") is not None and again.total("hung2020", False) < 60.0


def test_the_clock_runs_during_a_step(tmp_path):
    """Oracle: the line rendered 1.1 s apart within one step shows a later elapsed time and less remaining."""
    p = _progress(tmp_path, {("a", True): (100.0, {}), ("b", True): (30.0, {})})
    p.start("a")
    p.update("long step")
    first = p._render().plain
    time.sleep(1.1)
    second = p._render().plain
    assert first.startswith("0 s elapsed") and second.startswith("1 s elapsed"), (first, second)
    assert "long step" in second and "[1/2] a" in second and "left" in second

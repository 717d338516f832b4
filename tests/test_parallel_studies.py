"""Studies in worker processes (``h2loop demo --jobs N``): the same files as one process writes, the progress
line's estimate for studies side by side, and a bad ``--jobs`` refused.

Oracles: the in-process run of the same study (its comparison.csv, report.md and figure names), and arithmetic
on recorded times.
"""

import time

import pytest
from rich.console import Console

from h2loop.cli.main import main
from h2loop.cli.parallel import ParallelProgress, run_parallel
from h2loop.cli.progress import Estimates
from h2loop.cli.reproduce import reproduce


def test_a_study_in_a_worker_writes_what_it_writes_in_process(tmp_path):
    """Oracle: maghfiroh2020 (quick) run in this process; the worker's comparison (numbers and file) and figures
    are identical (the report also prints the runs' wall times, which differ)."""
    console = Console(file=open(tmp_path / "o.txt", "w"))
    here = reproduce("maghfiroh2020", tmp_path / "here", quick=True, timings=None)["maghfiroh2020"]
    got = run_parallel(["maghfiroh2020"], {"maghfiroh2020": True}, tmp_path / "worker", 1, Estimates(None),
                       console)["maghfiroh2020"]
    assert (got.folder / "comparison.csv").read_text() == (here.folder / "comparison.csv").read_text()
    assert got.captions == here.captions and got.rows == here.rows
    assert sorted(p.name for p in got.folder.glob("*.png")) == sorted(p.name for p in here.folder.glob("*.png"))


def test_remaining_time_of_studies_side_by_side(tmp_path):
    """Oracle: last runs a = 100 s, b = 30 s, c = 50 s on 2 workers. With a 10 s in and b 5 s in, c queued:
    what is left is max(90, (90 + 25 + 50) / 2) = 90 s; once a is done, (25 + 50) / 2 = 37.5 s."""
    est = Estimates(None)
    for name, total in (("a", 100.0), ("b", 30.0), ("c", 50.0)):
        est.record(name, True, total, {})
    p = ParallelProgress(Console(file=open(tmp_path / "o.txt", "w")), ["a", "b", "c"],
                         {"a": True, "b": True, "c": True}, est, 2)
    now = time.time()
    p.update("a", "starting", now - 10.0)
    p.update("b", "starting", now - 5.0)
    assert abs(p.remaining() - 90.0) < 0.5
    p.running.pop("a")
    p.done.add("a")
    assert abs(p.remaining() - 37.5) < 0.5
    assert "[1/3 done]" in p._render().plain and "b " in p._render().plain


def test_bad_jobs_is_refused(tmp_path, capsys):
    assert main(["demo", "--jobs", "0", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "--jobs" in err and "0" in err and not (tmp_path / "out").exists()


def test_a_failing_study_stops_the_others_without_waiting_for_them(tmp_path):
    """Oracle: the time a full garcia2012 takes (over 35 s in a worker). A study that fails at once (an unknown
    name: KeyError in its worker) raises here within seconds, its running neighbour terminated, not waited for;
    an interrupt takes the same path."""
    console = Console(file=open(tmp_path / "o.txt", "w"))
    t0 = time.perf_counter()
    with pytest.raises(KeyError):
        run_parallel(["garcia2012", "no_such_study"], {"garcia2012": False, "no_such_study": True}, tmp_path, 2,
                     Estimates(None), console)
    assert time.perf_counter() - t0 < 15.0
    assert not (tmp_path / "garcia2012" / "report.md").exists()

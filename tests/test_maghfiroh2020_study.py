"""The maghfiroh2020 study (seed 001) end to end, reduced Pareto sweep.

Oracles: the paper's published numbers (Tables 1-4, section 3: K_LQR = [1.97 0.14], PID settling 30 s and
fuzzy-PID 34 s at 200 rpm, which fix Ts) and its qualitative claims (fuzzy-PID saves energy against PID at a
small ISE cost; LQR lowest ISE); the Pareto definition (no design dominates a front member).
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from h2loop.studies import get_study
from h2loop.studies.comparison import COLUMNS
from h2loop.studies.maghfiroh2020_pareto import pareto_mask


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    steps = []
    r = get_study("maghfiroh2020").reproduce(out, quick=True, progress=steps.append)
    return out / "maghfiroh2020", r, steps


def test_outputs_written(result):
    """Oracle: the study contract (comparison.csv with the shared columns, report.md, Figures 5-7 +
    Pareto)."""
    d, r, steps = result
    names = sorted(p.name for p in d.iterdir())
    for f in ("comparison.csv", "report.md", "fig5_noload.png", "fig6_loaded.png", "fig7_speed_variation.png",
              "pareto_ise_energy.png", "summary.json"):
        assert f in names
    with (d / "comparison.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == COLUMNS and len(rows) > 80
    assert steps and "Pareto" in steps[-1]
    assert "does not hold" in (d / "report.md").read_text() or "holds" in (d / "report.md").read_text()


def _row(r, quantity):
    return next(x for x in r["rows"] if x.quantity == quantity)


def test_lqr_gain_and_sample_time(result):
    """Oracle: section 3 K_LQR = [1.97 0.14] (continuous LQR of eq. 1, exact); Table 1 200 rpm settling
    (PID 30 s, fuzzy-PID 34 s) within 15 % with Ts = 0.5 s."""
    _, r, _ = result
    assert _row(r, "LQR gain K1").reproduced == pytest.approx(1.97, abs=1e-12)
    assert _row(r, "LQR gain K2").reproduced == pytest.approx(0.14, abs=1e-12)
    for q, pub in (("no-load 200 rpm, PID: settling time", 30.0),
                   ("no-load 200 rpm, Hybrid fuzzy-PID: settling time", 34.0)):
        row = _row(r, q)
        assert row.published == pub and abs(row.rel_error) < 0.15


def test_claims_fuzzy_saves_energy_at_small_ise_cost(result):
    """Oracle: Table 4 / abstract: the fuzzy-PID uses less energy than the PID in every test, ISE within +5 %
    (published +6.48 % at most); the LQR has the lowest ISE (Tables 1-3)."""
    _, r, _ = result
    m = r["metrics"]
    for test, v in m.items():
        assert v["fuzzy_pid"]["Energy"] < v["pid"]["Energy"], test
        assert v["fuzzy_pid"]["ISE"] < 1.05 * v["pid"]["ISE"], test
        assert v["lqr"]["ISE"] <= min(x["ISE"] for x in v.values()) + 1e-9, test
    saving = 100 * (1 - m["nl100"]["fuzzy_pid"]["Energy"] / m["nl100"]["pid"]["Energy"])
    assert 1.0 < saving < 6.0  # published 3.6 % (Table 4)


def test_pareto_mask_definition():
    """Oracle: the definition of non-domination on a hand-made set."""
    e = np.array([1.0, 2.0, 3.0, 2.5, 1.5])
    s = np.array([5.0, 3.0, 1.0, 3.5, 5.0])
    assert pareto_mask(e, s).tolist() == [True, True, True, False, False]


def test_report_page_shows_every_declared_figure(result, tmp_path):
    """Oracle: the figures the study declares (``maghfiroh2020_figures.declared_figures(quick=True)``), each
    decoded by headless chromium in the page (naturalWidth > 0); the page's text has no raw Markdown, nan
    or -0.0 %."""
    from h2loop.studies import maghfiroh2020_figures
    from h2loop.studies.index import write_index
    from page_check import assert_readable, probe

    d, r, _ = result
    declared = maghfiroh2020_figures.declared_figures(quick=True)
    assert set(declared) == {Path(f).name for f in r["figures"]}
    seen = probe(write_index(d.parent, {"maghfiroh2020": r}), tmp_path)
    assert_readable(seen, declared)


@pytest.mark.slow
def test_full_reproduction(tmp_path):
    """Oracle: as the quick run, with the full sweep (PID 900, LQR 400, fuzzy-PID 10,648 designs)."""
    r = get_study("maghfiroh2020").reproduce(tmp_path, quick=False)
    assert (tmp_path / "maghfiroh2020" / "pareto_ise_energy.png").is_file()
    assert r["metrics"]["var"]["fuzzy_pid"]["Energy"] < r["metrics"]["var"]["pid"]["Energy"]

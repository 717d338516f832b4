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
from h2loop.studies.maghfiroh2020.pareto import pareto_mask
from h2loop.studies.published import load_published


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
    assert steps and any("Pareto" in s for s in steps)
    assert "does not hold" in (d / "report.md").read_text() or "holds" in (d / "report.md").read_text()


def _row(r, quantity):
    return next(x for x in r.rows if x.quantity == quantity)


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
    m = r.results.metrics
    for test, v in m.items():
        assert v["fuzzy_pid"].energy < v["pid"].energy, test
        assert v["fuzzy_pid"].ise < 1.05 * v["pid"].ise, test
        assert v["lqr"].ise <= min(x.ise for x in v.values()) + 1e-9, test
    saving = 100 * (1 - m["nl100"]["fuzzy_pid"].energy / m["nl100"]["pid"].energy)
    assert 1.0 < saving < 6.0  # published 3.6 % (Table 4)


def test_every_published_number_has_its_row(result):
    """Oracle: studies/data/maghfiroh2020_published.toml: one row per published number, in its order, each with
    a computed value."""
    _, r, _ = result
    assert [x.quantity for x in r.rows] == [p.quantity for p in load_published("maghfiroh2020")]
    assert all(x.reproduced is not None for x in r.rows)


def test_pareto_mask_definition():
    """Oracle: the definition of non-domination on a hand-made set."""
    e = np.array([1.0, 2.0, 3.0, 2.5, 1.5])
    s = np.array([5.0, 3.0, 1.0, 3.5, 5.0])
    assert pareto_mask(e, s).tolist() == [True, True, True, False, False]


def test_report_page_shows_every_declared_figure(result, tmp_path):
    """Oracle: the figures the study declares (``maghfiroh2020.figures.declared_figures(quick=True)``),
    which are the PNG files it wrote, each decoded by headless chromium in the page (naturalWidth > 0); the
    page's text has no raw Markdown, nan or -0.0 %, and cites only documents of the repository."""
    from h2loop.studies.index import write_index
    from h2loop.studies.maghfiroh2020 import figures
    from page_check import assert_readable, probe

    d, r, _ = result
    declared = figures.declared_figures(quick=True)
    assert set(declared) == {Path(f).name for f in r.figures} == {p.name for p in d.glob("*.png")}
    seen = probe(write_index(d.parent, {"maghfiroh2020": r}), tmp_path)
    assert_readable(seen, declared)


@pytest.mark.slow
def test_full_reproduction(tmp_path):
    """Oracle: as the quick run, with the full sweep (PID 900, LQR 400, fuzzy-PID 10,648 designs)."""
    r = get_study("maghfiroh2020").reproduce(tmp_path, quick=False)
    assert (tmp_path / "maghfiroh2020" / "pareto_ise_energy.png").is_file()
    m = r.results.metrics["var"]
    assert m["fuzzy_pid"].energy < m["pid"].energy

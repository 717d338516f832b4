"""The hung2020 study (studies.hung2020): reduced reproduction in `make test`, the full one under
`make reproduce`."""

import csv
import math
from pathlib import Path

import pytest

from h2loop import params
from h2loop.studies import hung2020
from h2loop.studies.comparison import COLUMNS
from h2loop.studies.hung2020 import consistency, figures
from h2loop.studies.hung2020.comparison import reference_rows
from h2loop.studies.published import load_published

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("hung2020")
    steps = []
    return out, hung2020.reproduce(out, quick=True, progress=steps.append), steps


def test_quick_reproduction_writes_every_output(quick):
    """Oracle: the study contract (comparison.csv columns, report.md, Figs. 3-10 as PNG, progress)."""
    out, res, steps = quick
    d = out / "hung2020"
    with (d / "comparison.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == COLUMNS + hung2020.COMPARE_WITH  # the fitted set's column beside hung2020's
    assert hung2020.COMPARE_WITH == ("hung2020_fit",)
    assert len(rows) == len(res.rows) >= 20
    fitted = [r for r in rows if r["reproduced"] and r["hung2020_fit"]]
    assert len(fitted) >= 10 and any(r["hung2020_fit"] != r["reproduced"] for r in fitted)  # another set ran
    names = {p.name for p in res.figures}
    for n in (3, 4, 5, 6, 7, 8, 9, 10):
        assert any(name.startswith(f"fig{n:02d}_") for name in names), n
    for p in res.figures:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (d / "report.md").read_text()
    assert "Physical consistency" in report and "fig10_slope.png" in report
    assert steps and steps[0].startswith("Fig. 3")


def test_quick_rows_carry_sources(quick):
    """Oracle: every published number of studies/data/hung2020_published.toml names its table, figure or
    section, and the nominal efficiency of Table 2 (48 %) is reproduced to the printed digits."""
    _, res, _ = quick
    pub = {p.key: p for p in load_published("hung2020")}
    for row in res.rows:
        assert row.source.startswith(("Section", "Table", "Fig"))
    eff = next(r for r in res.rows if r.quantity == pub["nominal_efficiency"].quantity)
    assert round(eff.reproduced) == 48


def test_no_published_number_is_dropped(quick):
    """Oracle: studies/data/hung2020_published.toml: one row per published number, in its order; those the
    reduced run cannot compute (k = 30 is not run) and the motor's rating say "not computed" and why."""
    _, res, _ = quick
    pub = load_published("hung2020")
    assert [r.quantity for r in res.rows] == [p.quantity for p in pub]
    missing = {r.quantity: r for r in res.rows if r.reproduced is None}
    assert set(missing) == {"stack power, k = 30", "stack power gain, k = 10 -> 30", "distance gain, k = 30 -> 40",
                            "velocity gain, k = 30 -> 40", "electric motor power rating"}
    assert all(r.note.startswith("not computed: ") for r in missing.values())
    assert missing["stack power, k = 30"].cause == "not run" and "k = 30" in missing["stack power, k = 30"].note


def test_consistency_findings_of_the_spec():
    """Oracle: spec section 5 (printed digits): Faraday-implied 8.8 / 15.5 / 19.9 A, 0.97 / 0.92 / 0.91 V per
    cell, 77 / 74 / 72 % LHV; air/fuel 3.57 = (1.5/1.0)/(2·0.21); SLPM reading 1.19 V; drag area 1.1 m² for
    75 N at ~10 m/s; cut-off 3.7 m/s for 10 cells; 17.7 mV per cell from the pressure; M v/η 1400-1500."""
    pub, ps = {p.key: p.value for p in load_published("hung2020")}, params.load("hung2020")
    contrast = {"pi_fuel_lpm": [2.4, 4.6, 6.1], "k_power": {40.0: 346.0}, "force_max": 74.1,
                "pressure_gain": (5.6, 1.6, 1.4)}
    text, n = consistency.findings(pub, ps, contrast)
    assert len(text) == 5
    assert [round(i, 1) for i in n["implied stack current [A]"]] == [8.8, 15.5, 19.9]
    assert [round(v, 2) for v in n["implied cell voltage [V]"]] == [0.97, 0.92, 0.91]
    assert [round(100 * e) for e in n["implied efficiency [-]"]] == [77, 74, 72]
    assert [round(r, 2) for r in n["air/fuel ratio"]] == [3.59, 3.57, 3.58]
    assert round(n["air/fuel ratio at lambda = 1"], 2) == 3.57
    assert round(n["implied cell voltage, flows read as SLPM [V]"][0], 2) == 1.19
    assert round(n["implied drag area [m^2]"], 1) == 1.1
    assert round(n["assist cut-off speed, 10 cells [m/s]"], 1) == 3.7
    assert round(1000 * n["Nernst gain 1.0 -> 3.5 bar [V/cell]"], 1) == 17.7
    lo, hi = n["M v / eta [kg m/s]"]
    assert 1350 < lo < hi < 1550
    assert math.isclose(n["launch peak force [N]"], (0.9 * 22 + 0.175 * 125 / 4) / 0.34, rel_tol=1e-12)


@pytest.mark.parametrize("name", ["hung2020_flat", "hung2020_slope", "hung2020_slope_pi"])
def test_scenario_files_validate_with_overrides(name):
    """Oracle: the scenario-file format and the parameter ranges of hung2020 (cells >= 1, pressures > 0)."""
    io = pytest.importorskip("h2loop.io")
    over = {"plant.stack.cells": 30, "plant.stack.fuel_pressure": 2.5}
    spec = io.load_scenario(SCENARIOS / f"{name}.toml", over)
    assert spec.params["plant.stack.cells"] == 30 and spec.params["plant.stack.fuel_pressure"] == 2.5
    assert spec.scenario.duration == 120.0
    assert spec.params["controller.speed_control"] is name.endswith("_pi")
    from h2loop.core import ParameterError

    with pytest.raises(ParameterError, match=r"plant\.stack\.fuel_pressure"):
        io.load_scenario(SCENARIOS / f"{name}.toml", {"plant.stack.fuel_pressure": 0.0})


def test_report_page_shows_every_declared_figure(quick, tmp_path):
    """Oracle: the figures the study declares (``hung2020.figures.declared_figures(quick=True)``),
    which are the PNG files it wrote, each decoded by headless chromium in the page (naturalWidth > 0); the
    page's text has no raw Markdown, nan or -0.0 %, and cites only documents of the repository."""
    from h2loop.studies.index import write_index
    from page_check import assert_readable, probe

    out, res, _ = quick
    declared = figures.declared_figures(quick=True)
    assert set(declared) == {Path(f).name for f in res.figures} == {p.name for p in (out / "hung2020").glob("*.png")}
    seen = probe(write_index(out, {"hung2020": res}), tmp_path)
    assert_readable(seen, declared)


@pytest.mark.slow
def test_full_reproduction(tmp_path):
    """Oracle: spec section 6 reference values (independent implementation) inside the full study, and the
    calibration targets of spec section 4 (P_fc(k=40) 339 W, PI slope powers 571 / 722 W, drops 10.7 / 16.7 %
    within 7 %)."""
    res = hung2020.reproduce(tmp_path, quick=False)
    text = (tmp_path / "hung2020" / "report.md").read_text()
    assert "Reference values of an independent implementation" in text
    rows = {r.quantity: r for r in res.rows}
    for q in ("stack power with control, grade 1.7 %", "stack power with control, grade 2.6 %",
              "speed drop without control, grade 1.7 %", "speed drop without control, grade 2.6 %"):
        assert abs(rows[q].rel_error) < 0.07, q
    assert max(e for *_, e in reference_rows(res.results)) < 1e-8

"""The hybrid study (hybrid.md §8): `h2loop study hybrid_bicycle`.

Oracles: the spec's stack-only reference by distance (§12.9: 0.9330 g/km at k = 40 on R1) and its stack-only
speeds (§8.1), the energy closure of §7 (residual ≤ 1e-6 required by the issue), the declared design counts
(≥ 1000 designs in the full study, counted from the sweep files it writes), dominance by hand for the Pareto
front, and the files the study declares.
"""

import json

import numpy as np
import pandas as pd
import pytest

from h2loop.cli.main import main
from h2loop.studies import get_study
from h2loop.studies.hybrid_bicycle.analysis import CAP, CELLS, M, answer, pareto_front
from h2loop.studies.hybrid_bicycle.cases import EMS, GRIDS, QUICK_EMS, ROUTES, _scenario_text, _sweep_text
from h2loop.sweep import load_sweep
from h2loop.sweep.designs import designs


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("hybrid_study")
    assert main(["study", "hybrid_bicycle", "--quick", "--out", str(out)]) == 0
    return out / "hybrid_bicycle"


def test_quick_study_writes_what_it_declares(quick):
    mod = get_study("hybrid_bicycle")
    for name in mod.declared_figures(quick=True):
        assert (quick / name).stat().st_size > 1000, name
    assert (quick / "comparison.csv").read_text().startswith("quantity,unit,published,reproduced")
    text = (quick / "report.md").read_text()
    for heading in ("## Answer", "## Designs by energy manager", "## Stack-only baseline", "## Findings"):
        assert heading in text
    summary = json.loads((quick / "summary.json").read_text())
    cells, caps, _ = GRIDS[(True, "R1")]
    assert summary["designs"] == len(cells) * len(caps) * len(QUICK_EMS)
    assert 0.0 <= summary["energy balance residual [-]"] <= 1e-6
    # the sweep files are re-runnable as they are
    for ems in QUICK_EMS:
        assert len(designs(load_sweep(quick / "sweeps" / f"{ems}_R1.toml"))) == len(cells) * len(caps)


def test_quick_baseline_matches_the_spec(quick):
    base = json.loads((quick / "summary.json").read_text())["stack-only baseline"]["R1"]
    assert base["40"]["hydrogen [g/km]"] == pytest.approx(0.9330, abs=5e-5)  # hybrid.md §12.9, by distance
    assert base["40"]["ride feasible"] and not base["20"]["ride feasible"]
    # §8.1: k = 20 falls to 6.52 m/s on the time staircase; by distance the same grades, within 1 %
    assert base["20"]["min speed after 200 m [m/s]"] == pytest.approx(6.52, rel=0.01)


def test_quick_answer_rides_with_the_small_stack(quick):
    """§8.3's expected answer: k = 20 with 8 Ah rides R1 (the battery covers the climbs)."""
    a = json.loads((quick / "summary.json").read_text())["answers"][0]
    assert a["route"] == "R1" and a["hybrid smallest cells"] == 20.0 and a["stack-only smallest cells"] == 40.0


def test_full_study_declares_at_least_1000_designs(tmp_path):
    n = 0
    for route in ROUTES:
        (tmp_path / f"scenario_{route}.toml").write_text(_scenario_text(route))
        for ems in EMS:
            path = tmp_path / f"{ems}_{route}.toml"
            path.write_text(_sweep_text(route, ems, quick=False))
            spec = load_sweep(path)
            assert spec.base.params["controller.ems.kind"] == ems
            assert spec.base.params["controller.route"] == ROUTES[route][0]
            n += len(designs(spec))
    cells, caps = GRIDS[(False, "R1")][:2]
    assert set(cells) >= {20.0, 25.0, 30.0, 35.0, 40.0} and set(caps) >= {4.0, 8.0, 16.0}  # the spec's grid
    assert n == len(EMS) * (21 * 13 + 5 * 3) and n >= 1000


def _frame(points):
    rows = [{CELLS: k, CAP: q, "ems": e, "route": "R1", "status": "ok", "rides": r,
             M("SOC-corrected hydrogen [g/km]"): h, M("hydrogen [g/km]"): h, M("SOC change [-]"): 0.0}
            for k, q, e, h, r in points]
    return pd.DataFrame(rows)


def test_pareto_front_by_hand():
    df = _frame([(20, 8, "a", 1.20, True), (20, 4, "b", 1.10, True), (25, 8, "a", 1.15, True),
                 (25, 8, "b", 1.05, True), (30, 8, "a", 1.08, True), (35, 8, "a", 0.90, False),
                 (40, 8, "a", 0.95, True)])
    front = pareto_front(df)
    # (20, 1.10) best of 20; (25, 1.05) beats it; (30, 1.08) dominated by (25, 1.05); 35 does not ride
    assert list(zip(front[CELLS], front[M("SOC-corrected hydrogen [g/km]")], strict=True)) == \
        [(20, 1.10), (25, 1.05), (40, 0.95)]


def test_answer_by_hand():
    df = _frame([(20, 4, "a", 1.3, False), (20, 8, "a", 1.2, True), (20, 16, "b", 1.1, True), (25, 8, "a", 1.0, True)])
    base = {20.0: {"ride feasible": False, "hydrogen [g/km]": 0.5}, 40.0: {"ride feasible": True,
                                                                          "hydrogen [g/km]": 1.0}}
    a = answer(df, base)
    assert a["hybrid smallest cells"] == 20 and a["energy manager"] == "b" and a["capacity [A h]"] == 16
    assert a["smallest capacity riding at that stack [A h]"] == 8
    assert a["stack-only smallest cells"] == 40.0
    assert a["extra hydrogen [%]"] == pytest.approx(10.0)
    assert np.isfinite(a["hydrogen [g/km]"])


def test_unknown_study_is_one_line(capsys, tmp_path):
    assert main(["study", "hybrid", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "hybrid_bicycle" in err and "Traceback" not in err

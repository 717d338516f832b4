"""The ethanol-chain study in quick mode: files, summary, the sweep through h2loop sweep, the reference rows.

Oracles: the study contract (issue 12: summary.json keys, comparison.csv, report.md, the declared figures); the
sweep datasets read back independently (the minimum buffer volume recomputed from the Parquet rows, the design
count of the grid); the spec's reference values (§6 initial state, §7 p_B at 240 s, §9 first-climb derate).
"""

import csv
import json

import numpy as np
import pandas as pd
import pytest

from h2loop.studies import STUDIES
from h2loop.studies import ethanol_bicycle as study
from h2loop.studies.published import load_published


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("chain_study")
    steps = []
    return study.reproduce(out, quick=True, progress=steps.append), steps


def test_registered_and_writes_its_files(result):
    assert "ethanol_bicycle" in STUDIES
    d = result[0].folder
    for name in ["summary.json", "comparison.csv", "report.md", *study.declared_figures(quick=True)]:
        assert (d / name).is_file(), name
    assert (d / "comparison.csv").read_text().startswith("quantity,unit,published,reproduced,rel_error,source,note")
    assert "## The buffer sweep" in (d / "report.md").read_text()


def test_summary_numbers(result):
    s = json.loads((result[0].folder / "summary.json").read_text())
    for key in ("ethanol per km [g/km]", "system efficiency [-]", "minimum buffer volume [L]",
                "worst anode CO [ppm]", "simulation wall time [s]", "ride cost ratio [-]"):
        assert key in s, key
    assert 3.0 < s["ethanol per km [g/km]"] < 10.0 and 0.2 < s["system efficiency [-]"] < 0.5
    assert max(s["atom balance closure [-]"].values()) <= 1e-12
    assert s["H2 ledger residual [mol]"] <= 1e-12 * s["chain"]["final H2 produced [mol]"]
    assert 0.1 < s["reformer residual peak fraction [-]"]["C"] < 0.3  # spec finding 7: 18 % near 120 s


def test_sweep_minimum_volume_from_the_datasets(result):
    d, q = result[0].folder, study.QUICK
    best = None
    n = 0
    for slug in ("table3", "simc", "optimised"):
        df = pd.read_parquet(d / f"sweep_{slug}" / "results")
        n += len(df)
        ok = df[(df["status"] == "ok") & (df["metric:derate time [s]"] == 0.0)]
        if len(ok):
            v = 1000 * ok["plant.buffer.volume"].min()
            best = v if best is None else min(best, v)
    assert n == 3 * len(q.volumes) * len(q.setpoints)
    s = json.loads((d / "summary.json").read_text())
    assert s["sweep designs"] == n
    if best is None:
        assert s["minimum buffer volume [L]"] is None
    else:
        assert s["minimum buffer volume [L]"] == pytest.approx(best)
    worst = max(pd.read_parquet(d / f"sweep_{k}" / "results")["metric:max anode CO [ppm]"].max()
                for k in ("table3", "simc", "optimised"))
    assert s["worst anode CO [ppm]"] == pytest.approx(worst)


def test_reference_rows(result):
    with (result[0].folder / "comparison.csv").open() as f:
        rows = {r["quantity"]: r for r in csv.DictReader(f)}
    pub = {p.key: {"quantity": p.quantity, "value": p.value} for p in load_published("ethanol_bicycle")}
    assert len(rows) == len(pub)
    for key, tol in (("init_z_e", 2e-6), ("init_p_h2", 2e-5), ("coupling_p_b_240", 1e-6),
                     ("stair_min_p_b", 5e-4), ("stair_derate_time", 0.0)):
        r = rows[pub[key]["quantity"]]
        assert float(r["reproduced"]) == pytest.approx(pub[key]["value"], rel=tol, abs=1e-12), key
    assert np.isnan(float(rows[pub["stair_ethanol"]["quantity"]]["rel_error"] or "nan"))  # not run in quick mode
    assert rows[pub["stair_ethanol"]["quantity"]]["note"].startswith("not computed: the reference values are at 3600 s")
    assert rows[pub["flat_ethanol"]["quantity"]]["note"].startswith("not computed: the flat ride is not run")


def test_report_page_section(result, tmp_path):
    """The report page shows the study beside the papers: its section, comparison table and figures, decoded by
    headless chromium; no raw Markdown, nan or -0.0 %, and only documents of the repository cited."""
    from h2loop.studies.index import write_index
    from page_check import assert_readable, probe

    index = write_index(result[0].folder.parent, {"ethanol_bicycle": result[0]})
    page = index.read_text()
    assert '<section id="ethanol_bicycle">' in page and '<table class="comparison">' in page
    assert page.count("data:image/png;base64,") >= len(study.declared_figures(quick=True))
    assert_readable(probe(index, tmp_path), study.declared_figures(quick=True))

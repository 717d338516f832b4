"""The garcia2012 study in quick mode (structure 1, short horizons): files, Table 2, delay, claims."""

import csv
from pathlib import Path

import pytest

from h2loop.studies import garcia2012
from h2loop.studies.garcia2012 import figures
from h2loop.studies.garcia2012.claims import claims


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("garcia2012")
    steps = []
    r = garcia2012.reproduce(out, quick=True, progress=steps.append)
    return r, steps


def test_writes_comparison_report_and_figures(result):
    """Oracle: the study contract (comparison.csv columns, report.md, Figs. 1, 2, 5, 6 in quick mode)."""
    r, steps = result
    d = r.folder
    names = {p.name for p in d.iterdir()}
    assert {
        "comparison.csv",
        "report.md",
        "summary.json",
        "fig1_structure1_outputs.png",
        "fig2_structure1_inputs.png",
        "fig5_op_h2.png",
        "fig6_op_co.png",
    } <= names
    with open(d / "comparison.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["quantity", "unit", "published", "reproduced", "rel_error", "source", "note"]
    text = (d / "report.md").read_text()
    assert "all 30 pairings" in text and text.count("→H2, ") == 30
    assert steps[0].startswith("steady state")


def test_table2_and_delay_reproduced(result):
    """Oracle: seed Table 2 (6.39e-3 / 1.34e-4 mol/s) and section 3 (pure delay ≈ 11 s; spec §12: 11.0 s)."""
    by = {r.quantity: r for r in result[0].rows}
    assert abs(by["nominal outlet F_H2"].rel_error) < 1e-6
    assert abs(by["nominal outlet F_CO"].rel_error) < 1e-6
    t2 = by["pure delay of the dynamic response (t2% of F_H2, +10 % F_E step)"].reproduced
    assert t2 == pytest.approx(11.0, abs=0.15)


def test_no_published_number_is_dropped(result):
    """Oracle: studies/data/garcia2012_published.toml: one row per published number, in its order, then the
    five structures' own rows (Table 1 has no number); those of structures 2-5, which the reduced run does not
    run, say "not computed" and why, with the cause "not run"."""
    from h2loop.studies.published import load_published

    rows, pub = result[0].rows, load_published("garcia2012")
    assert [r.quantity for r in rows[:len(pub)]] == [p.quantity for p in pub]
    assert len(rows) == len(pub) + 5 and all(r.published is None for r in rows[len(pub):])
    missing = [(p, r) for p, r in zip(pub, rows, strict=False) if r.reproduced is None]
    assert {p.case for p, _ in missing} == {"setpoint S2", "setpoint S3", "setpoint S4", "setpoint S5",
                                            "tuning S2", "tuning S5"}
    for p, r in missing:
        assert r.note.startswith(f"not computed: structure {p.case[-1]} is not run in quick mode"), r.note
        assert r.cause == "not run"


def test_structure1_closed_loop_and_reachability(result):
    """Oracles: seed section 4 (structure 1 settles the H2 change in ≈ 200 s with Table 3 gains) and spec
    §11/§15 (structure 1 moves F_E +10.4 %, F_W +11.5 % at steady state; structures 3-5 not reachable)."""
    res = result[0].results
    h2 = res.closed[1].table3.h2
    assert 100 < h2.settling < 300
    reach = res.reach
    assert reach[1].published.within_limits
    assert reach[1].published.moves == pytest.approx([10.4, 11.5], abs=0.1)
    assert not any(reach[s].published.within_limits for s in (3, 4, 5))
    assert reach[2].published.within_limits
    assert res.controllability.structures[1].cn == pytest.approx(5.74, abs=0.01)
    verdicts = {c[0]: c[1] for c in claims(res)}
    assert verdicts["Structure 1 needs F_E +17 % and F_W −6 % (Fig. 2)"] == "refuted"


def test_optimisation_tuner_does_not_worsen_simc(result):
    """Oracle: the optimiser's own objective (ISE + λ·effort) must not get worse than at its start (SIMC)."""
    o = result[0].results.optimised[1]
    assert o.evaluations <= 15
    assert o.cost <= o.cost_simc
    assert "J optimised" in (result[0].folder / "report.md").read_text()


def test_report_page_shows_every_declared_figure(result, tmp_path):
    """Oracle: the figures the study declares (``garcia2012.figures.declared_figures(quick=True)``),
    which are the PNG files it wrote, each decoded by headless chromium in the page (naturalWidth > 0); the
    page's text has no raw Markdown, nan or -0.0 %, and cites only documents of the repository."""
    from h2loop.studies.index import write_index
    from page_check import assert_readable, probe

    r = result[0]
    declared = figures.declared_figures(quick=True)
    assert set(declared) == {Path(f).name for f in r.figures} == {p.name for p in r.folder.glob("*.png")}
    seen = probe(write_index(r.folder.parent, {"garcia2012": r}), tmp_path)
    assert_readable(seen, declared)


@pytest.mark.slow
def test_full_study_claims(tmp_path):
    """Oracle: seed sections 4-6 (structure 1 ≈ 200 s and fastest; structure 2 over 2000 s; OP2 lowest
    overshoot) and spec §15 (structures 3-5 not reachable), on the full-length scenarios."""
    r = garcia2012.reproduce(tmp_path, quick=False)
    verdicts = {c[0]: c[1] for c in claims(r.results)}
    assert verdicts["Structure 1 settles in about 200 s (Fig. 1)"] == "confirmed"
    assert verdicts["Structure 1 is the fastest"] == "confirmed"
    assert verdicts["Structure 2 needs more than 2000 s (Fig. 3)"] == "confirmed"
    assert verdicts["OP2 has the lowest overshoot (Figs. 5-6)"] == "confirmed"
    assert {p.name for p in (tmp_path / "garcia2012").glob("fig*.png")} >= {
        "fig3_structure2_outputs.png",
        "fig4_structure3_outputs.png",
    }

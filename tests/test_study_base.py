"""The Study abstraction (h2loop.studies.base, case, published, report): cases through the library, every
published number kept, one report model for report.md and the page.

Oracles: the analytic final value of a PI loop on a first-order lag (integral action: output = set point);
the published numbers given (one row each, "not computed" with its reason when no value is computed); the
report model's text, rendered to Markdown and HTML and compared with what it holds.
"""

import re
from pathlib import Path

import pytest

from h2loop.core import Constant, H2loopError, Scenario, SolverOptions, Step
from h2loop.studies import (
    Case,
    Comparison,
    Figure,
    Items,
    NotComputed,
    Paragraph,
    Published,
    Report,
    Section,
    Study,
    Table,
)
from h2loop.studies.comparison import Row
from h2loop.studies.published import Computed, compare
from h2loop.studies.report import to_html, to_markdown

DOC = Path(__file__).resolve().parents[1] / "docs" / "extending.md"


def test_the_extending_example_runs(capsys):
    """Oracle: docs/extending.md's minimal study (its own asserts: the final outputs are the set point 1 to
    1e-4 after 60 s, the rise time is shown as not computed with its reason)."""
    text = DOC.read_text()
    section = text[text.index("## Adding a study"):]
    section = section[:section.index("\n## ", 5)]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1
    exec(compile(blocks[0], str(DOC), "exec"), {"__name__": "extending_example"})
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 4 and out[-1].startswith("rise time, tau = 5 s None not computed")


def test_compare_keeps_every_published_number():
    """Oracle: the published numbers given, in order; the computed values given; the reasons given."""
    pub = [Published("a", "A", 2.0, "W", "Table 1", "c1", "m1", note="paper's note"),
           Published("b", "B", 4.0, "W", "Table 1", "c1", "m2", comment="h2loop's note", cause="model"),
           Published("c", "C", 1.0, "%", "Fig. 2", "c2", "m3", cause="model"),
           Published("d", "D", 1.0, "%", "Fig. 2", "c3", "m4")]
    values = {("c1", "m1"): 2.2, ("c1", "m2"): Computed(5.0, "from the run"),
              ("c2", "m3"): NotComputed("design left out", "not run")}
    rows = compare(pub, values, extra={"other set": {("c1", "m1"): 2.1}})
    assert [r.quantity for r in rows] == ["A", "B", "C", "D"]
    assert rows[0].reproduced == 2.2 and rows[0].note == "paper's note" and rows[0].extra == (("other set", 2.1),)
    assert rows[1].reproduced == 5.0 and rows[1].note == "from the run" and rows[1].cause == "model"
    assert rows[2].reproduced is None and rows[2].note == "not computed: design left out" and rows[2].cause == "not run"
    assert rows[3].reproduced is None and rows[3].note == "not computed: no value 'm4' of case 'c3'"
    assert rows[1].extra == (("other set", None),)


def test_one_report_model_two_renderings():
    """Oracle: the model's own text: every block in both renderings, the comparison where it is placed, the
    page leaving out what it shows itself (title, table, figures) and keeping the notes on the comparison."""
    rows = (Row("stack power", "W", 339.3, 346.1, "Fig. 4"),)
    rep = Report("T", (Paragraph("intro *em*"),), rows,
                 (Section("S1", (Items(("one", "two")),)),
                  Comparison("Published against reproduced", before=(Paragraph("read it so"),)),
                  Section("S2", (Table(("a", "b"), (("1", "`x`"),)),))),
                 (Figure("f.png", "Fig. 1: a line"),))
    md = to_markdown(rep)
    order = [md.index(s) for s in ("# T", "intro *em*", "## S1", "- one", "## Published against reproduced",
                                   "read it so", "| stack power | W | 339.3 | 346.1 | +2.0 % | Fig. 4 |  |", "## S2",
                                   "| 1 | `x` |", "## Figures", "![Fig. 1: a line](f.png)")]
    assert order == sorted(order)
    page = to_html(rep, level=4)
    assert "<p>intro <em>em</em></p>" in page and "<li>one</li>" in page and "<td><code>x</code></td>" in page
    assert "<h4>Notes on the comparison</h4><p>read it so</p>" in page.replace("\n", "")
    assert "stack power" not in page and "f.png" not in page and "<h4>S1</h4>" in page


def test_case_errors_name_the_case():
    with pytest.raises(H2loopError, match="case 'x': 1 labels for 2 designs"):
        Case("x", None, ({"plant.a": 1}, {"plant.a": 2}), ("one",))
    with pytest.raises(H2loopError, match="case 'y': give designs or controller_params"):
        Case("y", None, ({"plant.a": 1},), controller_params={"k": 1})


class _Lag(Study):
    """The textbook PI loop for two time constants; its "published" final value is the set point."""

    name, title = "textbook_first_order", "PI control of a first-order lag"

    def published(self):
        return tuple(Published(f"tau{t:g}", f"final output, tau = {t:g} s", 1.0, "-", "integral action", "lag",
                               f"final output [-], tau = {t:g} s") for t in (2.0, 5.0))

    def cases(self, params):
        sc = Scenario(40.0, {"reference": Step(1.0, 0.0, 1.0), "disturbance": Constant(0.0)},
                      solver=SolverOptions("rk4", 0.01))
        return (Case("lag", sc, ({"plant.time_constant": 2.0}, {"plant.time_constant": 5.0})),)

    def analyse(self, runs, params):
        return runs["lag"].trajectory["output [-]"][:, -1].tolist()

    def values(self, results, params):
        return {("lag", f"final output [-], tau = {t:g} s"): y for t, y in zip((2.0, 5.0), results, strict=True)}

    def figures(self, results, folder):
        return ()

    def report(self, results, rows, figures):
        return Report(self.title, rows=tuple(rows))


def test_compare_with_another_parameter_set_adds_a_column(tmp_path):
    """Oracle: the same parameter set run again gives the same numbers bit for bit; the column appears in
    comparison.csv and report.md under the set's name. The default system is the one the set names."""
    res = _Lag(compare_with=("textbook_first_order",)).reproduce(tmp_path)
    for row in res.rows:
        assert row.extra == (("textbook_first_order", row.reproduced),) and abs(row.reproduced - 1.0) < 1e-3
    header = (tmp_path / "textbook_first_order" / "comparison.csv").read_text().splitlines()[0]
    assert header == "quantity,unit,published,reproduced,rel_error,source,note,textbook_first_order"
    assert "| rel. error | textbook_first_order | source |" in (res.folder / "report.md").read_text()


def test_study_errors_name_what_to_fix(tmp_path):
    """Oracle: the boundary rules: an unknown parameter set in compare_with is refused before anything runs,
    with close matches; two cases of one name are refused."""
    with pytest.raises(H2loopError, match="unknown parameter set \\(compare_with\\) 'textbook_first_ordr'.*"
                                          "textbook_first_order"):
        _Lag(compare_with=("textbook_first_ordr",))

    class Twice(_Lag):
        def cases(self, params):
            return super().cases(params) * 2

    with pytest.raises(H2loopError, match="Twice declares two cases named 'lag'"):
        Twice().run()

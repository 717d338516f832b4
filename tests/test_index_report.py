"""The main job's HTML report: self-contained (figures embedded, no network), tables coloured by deviation,
and rendered by a real headless browser (Debian's chromium): a screenshot shows the page, and the DOM the
browser built holds the tables and decoded images.

Oracles: the page's own data (the rows and report model it was built from, the comparison CSV written from
the same rows) and chromium's rendering.
"""

import csv
import math
import subprocess

import matplotlib.pyplot as plt
import pytest

from h2loop.io.markdown import markdown_to_html
from h2loop.studies import Figure, Items, Report, Section, StudyResult, Table
from h2loop.studies.comparison import Row, fmt_change, fmt_number, fmt_percent, summary, write_comparison
from h2loop.studies.index import deviation_class, write_index
from h2loop.studies.report import to_markdown
from page_check import assert_readable, chromium, flags, probe


def _result(folder, name, rows, report, **kw) -> StudyResult:
    return StudyResult(name, kw.get("title", "Demo study"), None, tuple(rows), report, folder, False,
                       kw.get("settings", {}), {}, 1.0)


@pytest.fixture()
def fake_run(tmp_path):
    d = tmp_path / "demo_study"
    d.mkdir()
    rows = [Row("stack power", "W", 339.3, 346.1, "Fig. 4"), Row("speed drop", "%", 10.7, 14.0, "Sec. 3.4"),
            Row("no number", "-", None, 3.0, "Sec. 5", "derived")]
    write_comparison(d / "comparison.csv", rows)
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [0, 1])
    fig.savefig(d / "fig1.png")
    plt.close(fig)
    report = Report("Demo", rows=tuple(rows), figures=(Figure("fig1.png", "Figure 1: a line"),), sections=(
        Section("Physical consistency", (Items(("a **finding** with `code`",)), Table(("a", "b"), (("1", "2"),)))),))
    (d / "report.md").write_text(to_markdown(report))
    results = {"demo_study": _result(d, "demo_study", rows, report, settings={"parameter set": "x"})}
    return tmp_path, write_index(tmp_path, results, wall=2.0)


def test_page_is_self_contained_and_coloured(fake_run):
    out, index = fake_run
    page = index.read_text()
    assert "data:image/png;base64," in page and "http://" not in page and "https://" not in page
    assert page.count('<tr class="ok">') == 1 and page.count('<tr class="far">') == 1
    assert page.count('<tr class="na">') == 1
    with (out / "demo_study" / "comparison.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert float(rows[0]["rel_error"]) == pytest.approx((346.1 - 339.3) / 339.3)
    assert deviation_class(0.049) == "ok" and deviation_class(-0.19) == "near" and deviation_class(None) == "na"


def test_markdown_is_commonmark_with_tables_and_figures():
    """Oracle: CommonMark (emphasis, lists, code, escaping of raw HTML) plus pipe tables; an image alone in its
    paragraph or list item becomes a figure with its alt text as caption, nothing of the Markdown left."""
    h = markdown_to_html("## T\n\ntext *it* **b**\n\n- x\n- ![cap *a*](f.png)\n\n```\na<b\n```\n\n"
                         "| a | b |\n|---|---|\n| 1 | 2 |\n\n<script>x</script>\n", shift=1)
    assert "<h3>T</h3>" in h and "<em>it</em>" in h and "<strong>b</strong>" in h and "a&lt;b" in h
    assert '<figure><img src="f.png" alt="cap a"><figcaption>cap <em>a</em></figcaption></figure>' in h
    assert "<td>2</td>" in h and "<script>" not in h and "![" not in h and "](" not in h


def test_numbers_for_readers():
    """Oracle: 4 significant digits by hand; never nan or a negative zero."""
    values = (1123.60022801, 10.1890791548, 0.006389999999, 1.34e-4, 3.1e6, 145384.0, -2.7027, 0.0, None, math.nan)
    assert [fmt_number(v) for v in values] == ["1124", "10.19", "0.00639", "1.34e-4", "3.1e6", "145400", "-2.703",
                                               "0", "", "–"]
    assert fmt_number(145384.0, 6) == "145384" and fmt_number(10.7, 6) == "10.7"
    assert fmt_percent(-1.997889714e-10) == "0.0 %" and fmt_percent(0.0200094) == "+2.0 %"
    assert fmt_percent(None) == "" and fmt_change(-0.0004, 3) == "0.000 %" and fmt_change(math.nan) == "–"


def test_summary_counts_and_causes():
    """Oracle: counting by hand: 1 row within 5 %, 2 within 20 %, 2 beyond 20 % with their causes."""
    rows = [Row("a", "W", 100.0, 101.0, "T1"), Row("b", "W", 100.0, 110.0, "T1"),
            Row("c", "W", 100.0, 200.0, "T1", cause="inconsistent"), Row("d", "W", 100.0, None, "T1",
                                                                           cause="not run"),
            Row("e", "%", 100.0, 100.0, "T1", cause="definition"), Row("f", "-", None, 3.0, "T1")]
    text = summary(rows)
    assert text.startswith("Of 4 published numbers, 1 are reproduced within 5 % and 2 within 20 %; the other 2:")
    assert "1 because the published number contradicts" in text and "1 because not run" in text
    assert "1 rows hold by definition" in text and "1 further rows" in text
    quick = summary(rows, quick=True)
    assert "1 because the reduced run" in quick and "contradicts" not in quick


def test_headless_browser_renders_tables_and_images(fake_run, tmp_path):
    """Oracle: chromium's screenshot and DOM: the one declared figure decoded, three tables, readable text."""
    exe = chromium()
    out, index = fake_run
    shot = tmp_path / "shot.png"
    subprocess.run([exe, *flags(tmp_path), f"--screenshot={shot}", "--window-size=1200,2000", index.as_uri()],
                   capture_output=True, timeout=120, check=True)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 10_000
    seen = probe(index, tmp_path)
    assert len(seen["images"]) == 1 and seen["tables"] >= 3
    assert_readable(seen, {"fig1.png": "Figure 1: a line"})
    assert ("Of 2 published numbers, 1 are reproduced within 5 % and 1 within 20 %; the other 1: 1 not yet "
            "explained") in seen["text"]


def test_a_row_that_holds_by_definition_is_not_rated(tmp_path):
    """Oracle: the summary's rule (a baseline's 100 % of itself is left out of the counts): its table row is
    shaded as not rated, not as reproduced within 5 %."""
    (tmp_path / "s").mkdir()
    rows = [Row("PID energy", "%", 100.0, 100.0, "Table 4", cause="definition"),
            Row("fuzzy-PID energy", "%", 96.4, 96.0, "Table 4")]
    res = _result(tmp_path / "s", "s", rows, Report("S", rows=tuple(rows)), title="S")
    page = write_index(tmp_path, {"s": res}).read_text()
    assert '<tr class="na"><td>PID energy</td>' in page and '<tr class="ok"><td>fuzzy-PID energy</td>' in page

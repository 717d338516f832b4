"""The main job's HTML report: self-contained (figures embedded, no network), tables coloured by deviation,
and rendered by a real headless browser (Debian's chromium): a screenshot shows the page, and the DOM the
browser built holds the tables and decoded images.

Oracles: the page's own data (the comparison CSV it was built from) and chromium's rendering.
"""

import csv
import re
import shutil
import subprocess

import matplotlib.pyplot as plt
import pytest

from h2loop.io.markdown import markdown_to_html
from h2loop.studies.comparison import Row, write_comparison
from h2loop.studies.index import deviation_class, write_index


@pytest.fixture()
def fake_run(tmp_path):
    d = tmp_path / "demo_study"
    d.mkdir()
    write_comparison(d / "comparison.csv", [Row("stack power", "W", 339.3, 346.1, "Fig. 4"),
                                             Row("speed drop", "%", 10.7, 14.0, "Sec. 3.4"),
                                             Row("no number", "-", None, 3.0, "Sec. 5", "derived")])
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [0, 1])
    fig.savefig(d / "fig1.png")
    plt.close(fig)
    (d / "report.md").write_text("# Demo\n\n## Physical consistency\n\n- a **finding** with `code`\n\n"
                                 "| a | b |\n|---|---|\n| 1 | 2 |\n\n![Figure 1: a line](fig1.png)\n")
    results = {"demo_study": {"title": "Demo study", "settings": {"parameter set": "x"}, "wall_s": 1.0}}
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


def test_markdown_subset():
    h = markdown_to_html("## T\n\ntext *it* **b**\n\n- x\n- y\n\n```\na<b\n```\n")
    assert "<h2>T</h2>" in h and "<em>it</em>" in h and "<li>y</li>" in h and "a&lt;b" in h


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_headless_browser_renders_tables_and_images(fake_run, tmp_path):
    exe = _chromium()
    if exe is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium): the browser check is skipped")
    out, index = fake_run
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / 'profile'}"]
    shot = tmp_path / "shot.png"
    subprocess.run([exe, *flags, f"--screenshot={shot}", "--window-size=1200,2000", index.as_uri()],
                   capture_output=True, timeout=120, check=True)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 10_000
    # the DOM after the browser parsed and laid out the page, with a script reading the decoded images
    probe = tmp_path / "probe.html"
    probe.write_text(index.read_text().replace(
        "</body>", "<script>window.onload=()=>{const i=[...document.images];document.title="
        "'IMAGES '+i.length+' '+i.filter(x=>x.complete&&x.naturalWidth>0).length+' TABLES '+"
        "document.querySelectorAll('table').length;}</script></body>"))
    dom = subprocess.run([exe, *flags, "--virtual-time-budget=5000", "--dump-dom", probe.as_uri()],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    m = re.search(r"<title>IMAGES (\d+) (\d+) TABLES (\d+)</title>", dom)
    assert m, dom[:500]
    n_img, n_ok, n_tab = map(int, m.groups())
    assert n_img == 1 and n_ok == 1 and n_tab >= 3

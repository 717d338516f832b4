"""The main job (`make demo` = `h2loop demo`): every study (seed papers and hybrid) into one HTML page.

Run here in its reduced form (`--quick`); the full job runs under `make demo` / `make reproduce`.
Oracle: the files each study must write (issue contract) and the page's content rendered by headless chromium.
"""

import re
import shutil
import subprocess

import pytest

from h2loop.cli.main import main
from h2loop.studies import STUDIES


@pytest.fixture(scope="module")
def demo_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    assert main(["demo", "--quick", "--out", str(out)]) == 0
    return out


def test_every_study_writes_its_outputs(demo_out):
    for name in STUDIES:
        d = demo_out / name
        assert (d / "comparison.csv").read_text().startswith(
            "quantity,unit,published,reproduced,rel_error,source,note"), name
        assert "## " in (d / "report.md").read_text()
        assert list(d.glob("*.png")), name


def test_index_has_one_section_per_study_with_tables_and_figures(demo_out):
    page = (demo_out / "index.html").read_text()
    for name in STUDIES:
        assert f'<section id="{name}">' in page
    assert page.count('<table class="comparison">') == len(STUDIES)
    assert page.count("data:image/png;base64,") >= 3 * len(STUDIES)
    assert "src=\"http" not in page and "href=\"http" not in page


def test_index_renders_in_a_headless_browser(demo_out, tmp_path):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium): the browser check is skipped")
    page = (demo_out / "index.html").read_text()
    probe = tmp_path / "probe.html"
    probe.write_text(page.replace(
        "</body>", "<script>window.onload=()=>{const i=[...document.images];document.title="
        "'IMAGES '+i.length+' '+i.filter(x=>x.complete&&x.naturalWidth>0).length+' SECTIONS '+"
        "document.querySelectorAll('section').length;}</script></body>"))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([exe, *flags, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                         capture_output=True, text=True, timeout=180, check=True).stdout
    m = re.search(r"<title>IMAGES (\d+) (\d+) SECTIONS (\d+)</title>", dom)
    assert m, dom[:300]
    n_img, n_ok, n_sec = map(int, m.groups())
    assert n_img == n_ok and n_img >= 3 * len(STUDIES) and n_sec == len(STUDIES)

"""The main job (`make demo` = `h2loop demo`): all three studies reproduced into one HTML page.

Run here in its reduced form (`--quick`); the full job runs under `make demo` / `make reproduce`.
Oracle: the files each study must write (issue contract) and the page's content rendered by headless chromium.
"""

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
    """Oracle: the PNG files each study wrote into its folder, each decoded by headless chromium
    (naturalWidth > 0) inside that study's section; no raw Markdown, nan or -0.0 % in the page's text, and every
    document it cites is in the repository."""
    from page_check import assert_readable, probe

    seen = probe(demo_out / "index.html", tmp_path)
    written = {(name, p.name) for name in STUDIES for p in (demo_out / name).glob("*.png")}
    assert len(written) >= 3 * len(STUDIES)
    decoded = {(i["section"], i["file"]) for i in seen["images"] if i["width"] > 0}
    assert written <= decoded, sorted(written - decoded)
    assert len(seen["images"]) == len(written)  # nothing shown twice, nothing from elsewhere
    assert_readable(seen, {f for _, f in written})

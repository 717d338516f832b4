"""Helper of the report-page tests: open an ``index.html`` in headless chromium (Debian's package) and read
back what the browser built: every image (its ``data-file`` and decoded width), the number of tables, the
cells of the comparison tables and the page's visible text."""

import html
import json
import re
import shutil
import subprocess

import pytest

PROBE = ("<script>window.onload=()=>{const p=document.createElement('pre');p.id='probe';"
         "p.textContent=JSON.stringify({images:[...document.images].map(x=>({file:x.dataset.file||'',"
         "width:x.complete?x.naturalWidth:0})),tables:document.querySelectorAll('table').length,"
         "cells:[...document.querySelectorAll('table.comparison td')].map(c=>c.innerText),"
         "text:document.body.innerText});document.body.appendChild(p);}</script></body>")
RAW_MARKDOWN = (r"!\[", r"\]\(", r"\*\*", r"```", r"^\s*\|.*\|\s*$", r"^#{1,6} ")


def chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium): the browser check is skipped")
    return exe


def flags(tmp_path) -> list[str]:
    return ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            f"--user-data-dir={tmp_path / 'profile'}"]


def probe(index, tmp_path) -> dict:
    """What chromium shows of ``index``: ``images`` [{file, width}], ``tables``, ``cells``, ``text``."""
    exe = chromium()
    page = tmp_path / "probe.html"
    page.write_text(index.read_text().replace("</body>", PROBE))
    dom = subprocess.run([exe, *flags(tmp_path), "--virtual-time-budget=10000", "--dump-dom", page.as_uri()],
                         capture_output=True, text=True, timeout=180, check=True).stdout
    m = re.search(r'<pre id="probe">(.*?)</pre>', dom, flags=re.S)
    assert m, dom[:500]
    return json.loads(html.unescape(m.group(1)))


def assert_readable(seen: dict, declared: dict) -> None:
    """Every declared figure decoded (naturalWidth > 0), no raw Markdown, no raw ``nan`` or ``-0.0 %``, no
    10-digit numbers in the comparison table, no reference document users do not have."""
    decoded = {i["file"] for i in seen["images"] if i["width"] > 0}
    assert set(declared) <= decoded, sorted(set(declared) - decoded)
    assert all(i["width"] > 0 for i in seen["images"])
    text = seen["text"]
    for pattern in RAW_MARKDOWN:
        assert not re.search(pattern, text, flags=re.M), pattern
    assert "missing figure" not in text
    assert not re.search(r"\bnan\b", text, flags=re.I) and not re.search(r"-0\.0+ ?%", text)
    assert "spec §" not in text and "spec section" not in text
    for cell in seen["cells"]:
        assert not re.fullmatch(r"-?\d*\.?\d{7,}(e-?\d+)?", cell.strip()), cell
        assert cell.strip() not in ("SI", "SI/s"), cell

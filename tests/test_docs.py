"""Every Python snippet in docs/ runs, and every `h2loop run|params|sweep` command in the shell snippets of
docs/ and README.md exits 0 (the `reproduce`/`demo` commands run in the study tests and under `make reproduce`).

Oracle: the documented commands themselves, executed as a user would from the repository root.
"""

import re
import shlex
from pathlib import Path

import pytest

from h2loop.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").rglob("*.md")) + [ROOT / "README.md"]


def _blocks(path, lang):
    return re.findall(rf"```{lang}\n(.*?)```", path.read_text(), flags=re.S)


PY = [(p, i, b) for p in DOCS if p.name != "README.md"  # README's Python runs in test_readme.py
      for i, b in enumerate(_blocks(p, "python"))]
SH = [(p, line) for p in DOCS for b in _blocks(p, "sh") for line in b.splitlines()
      if re.match(r"^\.venv/bin/h2loop (run|params|sweep)\b", line.strip())]


@pytest.mark.parametrize("path,i,code", PY, ids=[f"{p.relative_to(ROOT)}#{i}" for p, i, _ in PY])
def test_python_snippet_runs(path, i, code, monkeypatch, tmp_path):
    monkeypatch.chdir(ROOT)
    code = code.replace('"out/', f'"{tmp_path}/')
    exec(compile(code, f"{path.name} snippet {i}", "exec"), {"__name__": "__docs__"})


@pytest.mark.parametrize("path,line", SH, ids=[f"{p.name}: {ln[:60]}" for p, ln in SH])
def test_shell_snippet_runs(path, line, monkeypatch, tmp_path):
    monkeypatch.chdir(ROOT)
    args = [a.replace("out/", f"{tmp_path}/") for a in shlex.split(line.split("#")[0])[1:]]
    if args[:2] in (["sweep", "summary"], ["sweep", "plot"]):
        sweep_line = next(ln for _, ln in SH if ln.split()[1:2] == ["sweep"] and "summary" not in ln
                          and "plot" not in ln)
        setup = [a.replace("out/", f"{tmp_path}/") for a in shlex.split(sweep_line)[1:]]
        assert main(setup + ["--no-progress"]) == 0
    assert main(args) == 0, line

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
    if args[:1] == ["sweep"] and "ethanol_bicycle_buffer" in line:  # 513 one-hour rides: 20 s each here
        args += ["--set", "set.simulation.duration=20"]
    assert main(args) == 0, line


WALKTHROUGH = ROOT / "docs" / "extending.md"


def test_extending_walkthrough_runs_a_users_own_system(tmp_path, monkeypatch):
    """docs/extending.md's own-system walkthrough, file by file and command by command, in a fresh folder.

    Oracles: the steady state of the PI loop, T = T_set (integral action), where the heater gives what the
    walls lose, Q = UA (T_set - T_a) = 50 W/K × 16 K = 800 W (energy balance); the sweep holds every design of
    its grid (3 × 2) and its designs equal single runs with the same overrides.
    """
    import json
    import sys

    text = WALKTHROUGH.read_text()
    files = re.findall(r"```\w+ file=(\S+)\n(.*?)```", text, flags=re.S)
    assert {Path(f).name for f, _ in files} == {"thermal.py", "thermal.toml", "heating.toml", "gains.toml"}
    for name, body in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(body)
    monkeypatch.delitem(sys.modules, "thermal", raising=False)
    commands = [ln.strip()[2:] for b in re.findall(r"```console\n(.*?)```", text, flags=re.S)
                for ln in b.splitlines() if ln.strip().startswith("$ ")]
    assert commands[0] == "cd my_heating" and len(commands) == 5
    monkeypatch.chdir(tmp_path / "my_heating")
    for cmd in commands[1:]:
        args = shlex.split(cmd)
        assert args[0] == "h2loop"
        assert main(args[1:]) == 0, cmd
    final = json.loads(Path("out/heating/summary.json").read_text())["final"]
    assert abs(final["room.temperature [K]"] - 294.15) < 1e-6
    assert abs(final["heater.heat [W]"] - 50.0 * (294.15 - 278.15)) < 1e-3
    assert final["temperature setpoint [K]"] == 294.15
    from h2loop.sweep import read_results

    df = read_results("out/gains")
    assert len(df) == 6 and set(df["status"]) == {"ok"}
    row = df[(df["controller.kp"] == 1.0) & (df["controller.ki"] == 2e-4)].iloc[0]
    assert main(["run", "heating.toml", "--out", "out/one", "--set", "controller.kp=1.0",
                 "--set", "controller.ki=2e-4"]) == 0
    one = json.loads(Path("out/one/summary.json").read_text())["metrics"]
    assert row["metric:IAE"] == pytest.approx(one["IAE"], rel=1e-12)

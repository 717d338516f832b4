"""Every example scenario file in scenarios/ runs end to end through `h2loop run` and writes its four files.

Oracle: the CLI contract (exit status 0, the four result files, a summary whose final time is the duration).
"""

import json
import tomllib
from pathlib import Path

import pytest

from h2loop.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT / "scenarios").glob("*.toml"))
SHORTENED = {"ethanol_bicycle.toml": 4.0, "hybrid_bicycle_pedelec.toml": 20.0, "hybrid_bicycle_r200.toml": 20.0}
"""Scenarios run here over a shorter horizon [s] (their full runs take minutes; tests of their own cover them)."""


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_example_scenario_runs(path, tmp_path):
    out = tmp_path / "out"
    short = SHORTENED.get(path.name)
    extra = [] if short is None else ["--set", f"simulation.duration={short}"]
    assert main(["run", str(path), "--out", str(out), *extra]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["overview.png", "summary.json", "trajectory.csv", "trajectory.parquet"]
    summary = json.loads((out / "summary.json").read_text())
    duration = short or tomllib.loads(path.read_text())["simulation"]["duration"]
    assert summary["final"]["time [s]"] == pytest.approx(duration)

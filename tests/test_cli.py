"""The ``h2loop`` command as a user meets it: results written, and every user mistake answered with exit
status 2, a one-line message naming the key, and nothing written to --out.

Oracle: the CLI contract of the foundation issue (exit codes, file set, message content).
"""

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from h2loop.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SCEN = ROOT / "scenarios" / "first_order_pi.toml"


def test_run_writes_the_four_results(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(SCEN), "--out", str(out), "--set", "plant.gain=3.0"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["overview.png", "summary.json", "trajectory.csv",
                                                     "trajectory.parquet"]
    df = pd.read_parquet(out / "trajectory.parquet")
    csv = pd.read_csv(out / "trajectory.csv")
    assert list(df.columns) == list(csv.columns) and df.columns[0] == "time [s]"
    assert (df.values == csv.values).all()  # %.17g round-trips float64 exactly
    summary = json.loads((out / "summary.json").read_text())
    assert summary["overrides"]["plant.gain"] == 3.0
    assert abs(summary["final"]["output [-]"] - 1.0) < 1e-2
    assert (out / "overview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "trajectory.parquet" in capsys.readouterr().out


BAD = [
    (["--set", "plant.gian=3"], "plant.gian", "did you mean 'plant.gain'"),
    (["--set", "plant.time_constant=-1"], "plant.time_constant = -1", "valid is (0"),
    (["--set", "controller.kp=true"], "controller.kp = True", "valid is"),
    (["--set", "simulation.duraton=3"], "simulation.duraton", "did you mean 'simulation.duration'"),
    (["--set", "simulation.duration=-3"], "simulation.duration = -3", "> 0"),
    (["--set", "simulation.solver=\"rk5\""], "simulation.solver = 'rk5'", "rk4"),
    (["--set", "simulation.log_interval=0.7"], "simulation.log_interval = 0.7", "divisor of the duration"),
    (["--set", "simulation.log_interval=0.15"], "simulation.log_interval = 0.15", "whole multiple"),
    (["--set", "signals.reference.kind=\"stair\""], "signals.reference.kind = 'stair'", "steps"),
    (["--set", "signals.reference.times=[1.0]"], "signals.reference", "does not take"),
    (["--set", "signals.refrence.kind=\"constant\"", "--set", "signals.refrence.value=1.0"],
     "refrence", "did you mean 'reference'"),
    (["--set", "initial.outptu=1.0"], "outptu", "did you mean 'output'"),
    (["--set", "params=\"nope\""], "nope", "parameter set"),
    (["--set", "plantt.gain=1"], "plantt", "did you mean 'plant'"),
    (["--set", "noequals"], "noequals", "KEY=VALUE"),
]


@pytest.mark.parametrize("extra,names,hint", BAD, ids=[b[1] for b in BAD])
def test_user_mistakes_exit_2_name_the_key_and_write_nothing(tmp_path, capsys, extra, names, hint):
    out = tmp_path / "out"
    assert main(["run", str(SCEN), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("h2loop: error: ") and names in err and hint in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_bad_files(tmp_path, capsys):
    missing = tmp_path / "missing.toml"
    assert main(["run", str(missing), "--out", str(tmp_path / "o")]) == 2
    assert "cannot read scenario file" in capsys.readouterr().err
    broken = tmp_path / "broken.toml"
    broken.write_text("params = [unclosed\n")
    assert main(["run", str(broken), "--out", str(tmp_path / "o")]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    noparams = tmp_path / "noparams.toml"
    noparams.write_text("[simulation]\nduration = 1.0\n")
    assert main(["run", str(noparams), "--out", str(tmp_path / "o")]) == 2
    assert "needs 'params" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_runtime_failure_writes_nothing(tmp_path, capsys):
    """A run whose state blows up (RK4 far outside its stability region) fails with exit 2, no file left."""
    out = tmp_path / "out"
    args = ["run", str(SCEN), "--out", str(out), "--set", "plant.time_constant=1e-6"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "NaN or infinite" in err and "at t = " in err
    assert not out.exists()


def test_params_commands_and_help(capsys):
    assert main(["params", "list"]) == 0
    assert "textbook_first_order" in capsys.readouterr().out
    assert main(["params", "show", "textbook_first_order"]) == 0
    assert "plant.time_constant" in capsys.readouterr().out
    assert main(["params", "show", "textbok_first_order"]) == 2
    assert "did you mean" in capsys.readouterr().err


@pytest.mark.parametrize("cmd", [[], ["run"], ["params"], ["params", "list"], ["params", "show"],
                                 ["reproduce"], ["study"], ["demo"]])
def test_help_on_every_command(cmd):
    r = subprocess.run([sys.executable, "-m", "h2loop.cli.main", *cmd, "--help"], capture_output=True,
                       text=True)
    assert r.returncode == 0 and "usage: h2loop" in r.stdout


def test_version():
    r = subprocess.run([sys.executable, "-m", "h2loop.cli.main", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("h2loop ")

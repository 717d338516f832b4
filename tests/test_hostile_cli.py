"""The command line as a new user meets it: help without internal entries, values that are not numbers said to
be so, README naming the quick demo, and wrong types of ``--set`` values answered in one line.

Oracle: the CLI contract (exit 2, one ``h2loop: error:`` line naming the key) and the help text itself.
"""

import subprocess
import sys
from pathlib import Path

import pytest

from h2loop.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SCEN = ROOT / "scenarios" / "first_order_pi.toml"


@pytest.mark.parametrize("cmd", [[], ["sweep"], ["sweep", "summary"], ["sweep", "plot"], ["run"], ["params"],
                                 ["params", "list"], ["params", "show"], ["reproduce"], ["study"], ["demo"],
                                 ["fit"]])
def test_help_shows_no_suppressed_entries(cmd):
    r = subprocess.run([sys.executable, "-m", "h2loop.cli.main", *cmd, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "usage: h2loop" in r.stdout and "SUPPRESS" not in r.stdout, r.stdout
    if not cmd:
        assert "sweep-summary" not in r.stdout and "sweep summary DIR" in r.stdout


@pytest.mark.parametrize("item,hint", [
    ("controller.kp=abc", "controller.kp = 'abc' is not a number: valid is [-1e+06, 1e+06]"),
    ("plant.gain=1,5", "plant.gain = '1,5' is not a number"),
    ("simulation.duration=abc", "simulation.duration = 'abc' is not a number"),
    ("simulation.max_steps=many", "simulation.max_steps = 'many' is not a number"),
    ("initial.output=abc", "initial.output = 'abc' is not a number"),
    ("initial.output=1e308", "initial.output = 1e+308 is out of range: valid is a finite number with |x| <= 1e+12"),
    ("initial.output=nan", "initial.output = nan"),
    ("signals.reference.after=abc", "signals.reference.after = 'abc'"),
    ("signals.reference.after=1e308", "signals.reference.after = 1e+308"),
    ("signals=5", "signals = 5 must be a table"),
    ("initial=5", "initial = 5 must be a table"),
])
def test_set_values_of_the_wrong_kind(item, hint, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", str(SCEN), "--out", str(out), "--set", item]) == 2
    err = capsys.readouterr().err
    assert err.startswith("h2loop: error: ") and len(err.strip().splitlines()) == 1
    assert hint in err and "Traceback" not in err, err
    assert not out.exists()


def test_readme_mentions_the_quick_demo():
    assert "h2loop demo --quick" in (ROOT / "README.md").read_text()

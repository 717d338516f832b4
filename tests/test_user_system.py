"""A user's own parameter set and system outside the package (issue 11, point 6): the bad cases are clear
h2loop errors naming the key, the value and what is valid (the full walkthrough runs in tests/test_docs.py).

Oracle: the definition of the lookup — the set file relative to the scenario, ``module:function`` in the
set's folder.
"""

import sys

import pytest

from h2loop.cli.main import main
from h2loop.core import ParameterError
from h2loop.io.scenario_file import load_scenario
from h2loop.run import prepare

SET = """[set]
name = "mine"
system = "{system}"

["plant.gain"]
value = 2.0
unit = "-"
"""
SCENARIO = """params = "{params}"
[simulation]
duration = 1.0
"""
MODULE = """from h2loop.systems.first_order_pi import build as first_order

def build(params):
    raise RuntimeError("not called in these tests")
"""


def _project(tmp_path, system, params="sets/mine.toml"):
    (tmp_path / "sets").mkdir(exist_ok=True)
    (tmp_path / "sets" / "mine.toml").write_text(SET.format(system=system))
    (tmp_path / "sets" / "usermod_h2.py").write_text(MODULE)
    (tmp_path / "run.toml").write_text(SCENARIO.format(params=params))
    return tmp_path / "run.toml"


def test_set_file_relative_to_the_scenario(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path.parent)  # not the scenario's folder: the path is relative to the scenario
    spec = load_scenario(_project(tmp_path, "first_order_pi"))
    assert spec.params.name == "mine" and spec.params["plant.gain"] == 2.0
    with pytest.raises(ParameterError, match=r"params.*'missing.toml'.*existing parameter-set file"):
        load_scenario(_project(tmp_path, "first_order_pi", params="missing.toml"))


def test_bad_module_or_function_is_named(tmp_path, monkeypatch):
    monkeypatch.delitem(sys.modules, "usermod_h2", raising=False)
    with pytest.raises(ParameterError, match=r"set\.system.*'nomodule:build'.*nomodule\.py.*folder of the par"):
        prepare(load_scenario(_project(tmp_path, "nomodule:build")))
    with pytest.raises(ParameterError, match=r"set\.system.*'usermod_h2:nothing'.*function 'nothing'"):
        prepare(load_scenario(_project(tmp_path, "usermod_h2:nothing")))
    with pytest.raises(ParameterError, match=r"set\.system.*'bad-name:build'.*Python module name"):
        prepare(load_scenario(_project(tmp_path, "bad-name:build")))


def test_cli_says_it_in_one_line(tmp_path, capsys):
    assert main(["run", str(_project(tmp_path, "nomodule:build")), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "set.system" in err and "Traceback" not in err
    assert main(["params", "show", str(tmp_path / "sets" / "mine.toml")]) == 0
    assert "plant.gain" in capsys.readouterr().out

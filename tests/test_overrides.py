"""Overrides merge into a scenario (issue 11, point 7): ``h2loop sweep … --set set.simulation.duration=5`` sets
the duration and keeps the scenario's step and log interval. Oracle: the values written in
``scenarios/first_order_pi.toml`` (``step = 0.01``, ``log_interval = 0.1``, ``solver = "rk4"``)."""

from pathlib import Path

from h2loop.io import parse_overrides
from h2loop.io.scenario_file import apply_overrides, load_scenario
from h2loop.sweep import load_sweep

ROOT = Path(__file__).resolve().parents[1]


def test_sweep_set_of_one_simulation_key_keeps_the_others():
    spec = load_sweep(ROOT / "sweeps" / "first_order_pi_gains.toml",
                      parse_overrides(["set.simulation.duration=5"]))
    sc = spec.base.scenario
    assert sc.duration == 5.0
    assert sc.solver.method == "rk4" and sc.solver.step == 0.01 and sc.log_interval == 0.1


def test_a_table_override_merges_leaf_by_leaf():
    data = {"simulation": {"duration": 40.0, "step": 0.01, "log_interval": 0.1}, "plant": {"gain": 2.0}}
    out = apply_overrides(data, {"simulation": {"duration": 5.0}, "plant.gain": 3.0})
    assert out == {"simulation": {"duration": 5.0, "step": 0.01, "log_interval": 0.1}, "plant": {"gain": 3.0}}
    assert data["simulation"]["duration"] == 40.0  # the input is not changed


def test_run_set_with_a_table_value_keeps_the_others():
    spec = load_scenario(ROOT / "scenarios" / "first_order_pi.toml", parse_overrides(["simulation={duration=5}"]))
    assert spec.scenario.duration == 5.0 and spec.scenario.solver.step == 0.01 and spec.scenario.log_interval == 0.1

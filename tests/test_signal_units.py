"""Signals carry units (issue 11, point 2): a signal takes the unit of what it feeds — a plant input, a
controller output it stands in for, or the measurement a controller compares it with — or the unit it
declares; a mismatch is an error before anything runs; nothing is read from a name's first letter.

Oracles: the units of the plant's declared variables (a set-point of ``F_H2`` is in the mol/s of the output
``F_H2``, :data:`h2loop.models.reformer.OUTPUTS`), and the definition of dimensionless (``-``) for a signal
that feeds nothing with a unit.
"""

from pathlib import Path

import pytest

from h2loop import params
from h2loop.controllers import PID
from h2loop.core import ParameterError, Scenario
from h2loop.io.scenario_file import load_scenario
from h2loop.models import LinearPlant
from h2loop.models.reformer import OUTPUTS
from h2loop.run import prepare
from h2loop.sim.plan import make_plan
from h2loop.systems import build

ROOT = Path(__file__).resolve().parents[1]


def _loop():
    plant = LinearPlant([[-1.0]], [[1.0]], states=[("flow", "mol/s")], inputs=[("valve", "-")])
    return plant, PID("flow", "T_set", "valve", 0.1, kp=1.0, measurement_unit="mol/s")


def test_reference_takes_the_unit_of_its_measurement_not_of_its_name():
    plant, pid = _loop()
    cols = make_plan(plant, (pid,), Scenario(1.0, {"T_set": 1.0, "F_extra": 2.0})).columns
    assert "T_set [mol/s]" in cols  # tracked against "flow" [mol/s]; the name's "T" says nothing
    assert "F_extra [-]" in cols  # feeds nothing with a unit
    declared = make_plan(plant, (pid,), Scenario(1.0, {"T_set": 1.0, "F_extra": 2.0}, units={"F_extra": "W"}))
    assert "F_extra [W]" in declared.columns


def test_declared_unit_that_differs_is_an_error_naming_both():
    plant, pid = _loop()
    with pytest.raises(ParameterError, match=r"signals\.T_set\.unit.*'K'.*\[mol/s\].*reference for 'flow'"):
        make_plan(plant, (pid,), Scenario(1.0, {"T_set": 1.0}, units={"T_set": "K"}))
    with pytest.raises(ParameterError, match=r"signals\.valve\.unit.*'V'.*\[-\].*input 'valve'"):
        make_plan(plant, (), Scenario(1.0, {"valve": 1.0}, units={"valve": "V"}))


def test_reformer_setpoints_are_logged_in_mol_per_s():
    ps = params.load("garcia2012").with_overrides({"plant.nodes": 3})
    system = build(ps)
    unit = {v.name: v.unit for v in OUTPUTS}["F_H2"]
    assert unit == "mol/s"
    cols = make_plan(system.plant, system.controllers, Scenario(10.0, dict(system.signals))).columns
    assert "F_H2 setpoint [mol/s]" in cols and "F_CO setpoint [mol/s]" in cols
    assert "F_H2 setpoint [mol/s]" in system.overview


def test_scenario_file_unit_mismatch_fails_at_load(tmp_path):
    text = (ROOT / "scenarios" / "first_order_pi.toml").read_text()
    head = '[signals.disturbance]\nkind = "step"'
    assert head in text
    good, bad = tmp_path / "good.toml", tmp_path / "bad.toml"
    good.write_text(text.replace(head, head + '\nunit = "-"'))
    prepare(load_scenario(good))
    bad.write_text(text.replace(head, head + '\nunit = "W"'))
    with pytest.raises(ParameterError, match=r"signals\.disturbance\.unit.*'W'.*\[-\]"):
        prepare(load_scenario(bad))

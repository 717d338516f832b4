"""The ranges of a scenario's numbers are written once (:data:`h2loop.core.scenario.BOUNDS`) and enforced the
same way from a scenario file, from ``--set``, for a multirate group and from Python.

Oracle: the table itself: each bound's edge is accepted, a value just outside it is refused with a message
naming the key, the value and the table's range; the file's pydantic sections declare types only, so no second
copy of a range can drift from the table (before, the file allowed ``max_steps`` up to 1e7 and Python any).
"""

import pytest

from h2loop.core.errors import ParameterError
from h2loop.core.scenario import BOUNDS, Scenario, SolverOptions
from h2loop.io import load_scenario
from h2loop.io.scenario_file import GroupSection, SimulationSection
from h2loop.sim.solvers import RK4

OUTSIDE = {  # key: values just outside its bound, below and above
    "duration": (0.0, -3.0, 1.5e9),
    "step": (0.0, -1e-3, 2e4),
    "rtol": (0.0, 1.5),
    "atol": (0.0, 2.0),
    "max_steps": (0, -5, 10_000_001),
}
EDGES = {"duration": 1e9, "step": 1e4, "rtol": 1.0, "atol": 1.0, "max_steps": 10_000_000}
CASES = [(k, v) for k, vs in OUTSIDE.items() for v in vs]


def _file(tmp_path, simulation: dict, groups: dict | None = None):
    sim = {"duration": 2.0} | simulation
    text = 'params = "textbook_first_order"\n[simulation]\n' + "".join(f"{k} = {v!r}\n" for k, v in sim.items())
    if groups is not None:
        text += '[[simulation.groups]]\ncomponents = ["a"]\n' + "".join(f"{k} = {v!r}\n" for k, v in groups.items())
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def _message(name, value, key):
    return f"{name} = {value!r} is out of range: valid is {BOUNDS[key].text()}"


def test_every_bounded_key_has_cases():
    assert set(OUTSIDE) == set(BOUNDS) == set(EDGES)


@pytest.mark.parametrize("key,value", CASES, ids=[f"{k}={v}" for k, v in CASES])
def test_a_value_outside_is_refused_alike_from_a_file_from_set_and_from_python(tmp_path, key, value):
    want = _message(f"simulation.{key}", value, key)
    with pytest.raises(ParameterError) as e:
        load_scenario(_file(tmp_path, {key: value}))
    assert str(e.value) == want
    with pytest.raises(ParameterError) as e:
        load_scenario(_file(tmp_path, {}), {f"simulation.{key}": value})
    assert str(e.value) == want
    with pytest.raises(ParameterError) as e:
        Scenario(value) if key == "duration" else SolverOptions(**{key: value})
    assert str(e.value) == want
    if key == "step":
        with pytest.raises(ParameterError) as e:
            RK4(value)
        assert str(e.value) == want


@pytest.mark.parametrize("key,value", [c for c in CASES if c[0] != "duration"],
                         ids=[f"{k}={v}" for k, v in CASES if k != "duration"])
def test_a_groups_solver_is_checked_by_the_same_table(tmp_path, key, value):
    with pytest.raises(ParameterError) as e:
        load_scenario(_file(tmp_path, {}, {key: value}))
    assert str(e.value) == _message(f"simulation.groups[0].{key}", value, key)


@pytest.mark.parametrize("key", sorted(EDGES))
def test_the_edge_of_each_range_is_accepted(tmp_path, key):
    if key == "duration":
        spec = load_scenario(_file(tmp_path, {key: EDGES[key], "log_interval": 1e8}))
        assert spec.scenario.duration == EDGES[key]
    else:
        spec = load_scenario(_file(tmp_path, {key: EDGES[key]}, {key: EDGES[key]}))
        assert getattr(spec.scenario.solver, key) == EDGES[key]
        assert getattr(spec.scenario.solver.groups[0][1], key) == EDGES[key]


@pytest.mark.parametrize("model", [SimulationSection, GroupSection])
def test_the_file_sections_declare_no_second_copy_of_a_range(model):
    for name, field in model.model_fields.items():
        if name in BOUNDS or name == "log_interval":
            assert not field.metadata, f"{model.__name__}.{name} declares {field.metadata}: use BOUNDS"


def test_log_interval_lies_within_the_duration(tmp_path):
    for bad in (0.0, -1.0, 3.0):
        with pytest.raises(ParameterError, match=r"simulation\.log_interval = .* valid is \(0, 2\] s"):
            load_scenario(_file(tmp_path, {"log_interval": bad}))

"""Every registered parameter set loads, satisfies its own ranges, has units and sources, and builds its system.

Oracle: the registry contract (PyBaMM's registry test only compared names and missed a broken entry; this one
loads and builds every entry).
"""

import pytest

from h2loop import params, systems
from h2loop.core import ParameterError, UnknownNameError

NAMES = params.names()


def test_registry_is_not_empty():
    assert "textbook_first_order" in NAMES


@pytest.mark.parametrize("name", NAMES)
def test_every_set_loads_and_builds(name):
    ps = params.load(name)
    assert ps.name == name and ps.source and ps.description
    for key, p in ps.parameters.items():
        assert p.unit, f"{name}: {key} has no unit"
        assert key.split(".")[0] in ("plant", "controller", "analysis"), \
            f"{name}: key {key} outside plant./controller./analysis."
        p.check(p.value)
    system = systems.build(ps)
    assert system.plant.states


def test_unknown_set_suggests_close_names():
    with pytest.raises(UnknownNameError, match="did you mean 'textbook_first_order'"):
        params.load("textbook_first_ordr")


def test_override_validation_names_key_value_and_range():
    ps = params.load("textbook_first_order")
    with pytest.raises(ParameterError, match=r"plant.time_constant = -2.0 is out of range: valid is \(0, "):
        ps.with_overrides({"plant.time_constant": -2.0})
    with pytest.raises(UnknownNameError, match="did you mean 'plant.gain'"):
        ps.with_overrides({"plant.gian": 1.0})
    assert ps.with_overrides({"plant.gain": 3})["plant.gain"] == 3.0

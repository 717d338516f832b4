"""Every system's declared parameters and binding: a design applied to the built system (``values_for``) equals
the system rebuilt from the parameter set with that override (the oracle: the one generic build path)."""

import jax
import numpy as np
import pytest

from h2loop import params
from h2loop.core.declare import declared
from h2loop.systems import build
from h2loop.systems.reformer import gains


def _leaves(tree):
    return [np.asarray(x) for x in jax.tree_util.tree_leaves(tree)]


def _check_bound_keys(ps, scale=0.97):
    system = build(ps)
    assert system.binding is not None
    for key in system.binding.keys():
        value = ps.parameter(key).check(ps[key] * scale if ps[key] else 0.5 * ps.parameter(key).max)
        pp, cps = system.values_for({key: value})
        trees = (pp, *cps)
        ref = build(ps.with_overrides({key: value})).trees
        assert jax.tree_util.tree_structure(trees) == jax.tree_util.tree_structure(ref), key
        for a, b in zip(_leaves(trees), _leaves(ref), strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-15, atol=0, err_msg=key)
    return system


@pytest.mark.parametrize("kind", ["pid", "lqr", "fuzzy_pid"])
def test_conveyor_binding_equals_rebuild(kind):
    """Oracle: the rebuilt system, for each key the conveyor binds (plant and the controller kind's gains)."""
    system = _check_bound_keys(params.load("maghfiroh2020").with_overrides({"controller.type": kind}))
    keys = set(system.binding.keys())
    assert {"plant.drum_radius", "plant.belt_friction"} <= keys and "controller.u_max" not in keys
    assert "plant.motor.no_load_current" not in keys  # needs the motor-constant check: built per design


def test_first_order_binds_every_number():
    """Oracle: the rebuilt system; the plant's keys and the PI gains are numbers of the built system."""
    ps = params.load("textbook_first_order")
    system = _check_bound_keys(ps)
    assert set(system.binding.keys()) == {"plant.gain", "plant.time_constant", "controller.kp", "controller.ki"}


def test_plants_params_layout_is_their_declaration():
    """Oracle: core.declare's contract: a component's params pytree has one leaf per declared parameter."""
    for name in ("maghfiroh2020", "textbook_first_order"):
        plant = build(params.load(name)).plant
        paths = {tuple(k.key for k in path) for path, _ in jax.tree_util.tree_leaves_with_path(plant.params)}
        assert paths == {q.where for q in declared(plant)}, name


def test_reformer_gain_source_and_binding():
    """Oracle: Table 3 of García et al. (2012) (``controller.table3``) for ``gain_source = "table3"``; the
    explicit keys for ``"explicit"``, bound so that a design equals the rebuilt controller; no plant key bound
    (the default set-points are relative to the plant's own nominal point)."""
    ps = params.load("garcia2012").with_overrides({"plant.nodes": 3, "controller.structure": 2})
    assert gains(ps) == tuple(ps["controller.table3"][1])
    assert build(ps).binding.keys() == set()
    explicit = ps.with_overrides({"controller.gain_source": "explicit", "controller.kp1": 0.2,
                                  "controller.ki2": 5.0})
    assert gains(explicit) == (0.2, ps["controller.ki1"], ps["controller.kp2"], 5.0)
    system = _check_bound_keys(explicit)
    assert set(system.binding.keys()) == {"controller.kp1", "controller.ki1", "controller.kp2", "controller.ki2"}
    ctrl = system.controllers[0]
    assert float(ctrl.params["loop1"]["kp"]) == 0.2 and float(ctrl.params["loop2"]["ki"]) == 5.0
    paths = {tuple(k.key for k in path) for path, _ in jax.tree_util.tree_leaves_with_path(system.plant.params)}
    assert paths == {q.where for q in declared(system.plant)}

"""The W-method's Jacobian by forward differences and the costly initial state evaluated before the loop.

Oracles: the dense Jacobian by forward-mode AD (``jax.jacfwd``) of the reformer's right-hand side, whose blocks
the differences must reproduce to the truncation and rounding error of a forward difference (about √ε); the
batch of one design, which evaluates the initial state inside its loop.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params
from h2loop.core import ParameterError, Scenario, Step
from h2loop.models import LinearPlant
from h2loop.sim import batch, simulate, stack
from h2loop.sim.block_rosenbrock import block_pattern, difference_blocks, jacobian_blocks
from h2loop.sim.solvers import ROS34PW2
from h2loop.systems.reformer import make_plant


@pytest.fixture(scope="module")
def reformer():
    return make_plant(params.load("garcia2012").with_overrides({"plant.nodes": 4, "plant.layout": "285"}))


def test_difference_blocks_match_the_ad_jacobian_on_the_reformer(reformer):
    plant, p = reformer, reformer.params
    u = jnp.asarray(plant.nominal_inputs(p)) * jnp.array([1.1, 1, 1, 1, 1, 1])
    rng = np.random.default_rng(1)
    x = jnp.asarray(plant.initial_state(p)) * (1 + 0.01 * rng.standard_normal(len(plant.states)))
    f = lambda t, z: plant.f(t, z, u, p)  # noqa: E731
    pat = block_pattern(plant, len(plant.states))
    exact = jacobian_blocks(f, 0.0, x, pat)
    approx, dfdt = difference_blocks(f, 0.0, x, f(0.0, x), pat, 1e-10 / 1e-6)
    dense = np.asarray(jax.jacfwd(lambda z: f(0.0, z))(x))
    for a, e in zip(approx, exact, strict=True):
        assert np.max(np.abs(np.asarray(a) - np.asarray(e))) <= 1e-5 * np.max(np.abs(dense))
    assert np.max(np.abs(np.asarray(approx[0]) - np.asarray(exact[0])) / (np.abs(np.asarray(exact[0])) + 1e-3 *
                                                                       np.max(np.abs(dense)))) < 1e-4
    np.testing.assert_array_equal(np.asarray(dfdt), 0.0)  # an autonomous plant


def test_ros34pw2_refuses_an_unknown_jacobian():
    with pytest.raises(ParameterError, match="jacobian"):
        ROS34PW2(jacobian="secant")


def test_a_costly_initial_state_before_the_loop_equals_the_one_inside(reformer):
    """The single run evaluates the reformer's marching steady state before its loop; the batch of one design
    evaluates it inside. Same trajectory to rounding."""
    plant, p = reformer, reformer.params
    assert plant.costly_initial_state and not LinearPlant([[-1.0]], [[1.0]]).costly_initial_state
    u0 = np.asarray(plant.nominal_inputs(p))
    sig = {v.name: float(u0[i]) for i, v in enumerate(plant.inputs)}
    sig["F_E"] = Step(0.0, u0[0], 1.1 * u0[0])
    sc = Scenario(20.0, sig, solver=ROS34PW2(1e-7, 1e-12), tick=1.0)
    one = simulate(plant, None, sc)
    many = batch(plant, None, sc, plant_params=stack([p]))
    for v in plant.states[:: max(1, len(plant.states) // 12)]:
        np.testing.assert_allclose(many[v.label][0], one[v.label], rtol=1e-9, atol=1e-15)

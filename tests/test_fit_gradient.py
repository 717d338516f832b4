"""How a fit differentiates (h2loop.fitting.gradient): forward mode, reverse mode with and without
checkpointed ticks, diffrax's adjoints (recursive, backsolve) and its forward mode.

Oracle: central finite differences of the residuals. For fixed-step RK4 the Jacobian is exact, so it agrees to
1e-6 of each column's scale; through diffrax's adaptive step-size control the residuals are smooth only to about
its tolerance (1e-5 of the scale), and the backsolve adjoint solves the continuous adjoint equations, accurate to
the solver's tolerances (1e-4). Each option's Jacobian (taken as the optimiser takes it, ``jax.jacfwd`` of
``residuals_z``) is compared in the internal variables.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop.core.errors import ParameterError
from h2loop.fitting import Gradient, Stat, Target
from h2loop.fitting.problem import make_problem
from h2loop.io.scenario_file import load_scenario
from h2loop.run import prepare
from h2loop.sim import simulate

TRUTH = {"plant.time_constant": 5.0, "controller.ki": 0.5}
FREE = {"plant.time_constant": (4.0, 0.5, 50.0), "controller.ki": (0.4, 0.01, 10.0)}
TARGETS = {"mean": Target(Stat("output [-]", "mean", (1.0, 4.0)), 0.0),
           "peak u": Target(Stat("control input [-]", "max"), 0.0)}


def _problem(solver, gradient):
    spec = load_scenario("scenarios/first_order_pi.toml", {"simulation.solver": solver,
                                                             "simulation.duration": 4.0})
    system, scen = prepare(spec)
    pp, cps = system.values_for(TRUTH)
    tr = simulate(system.plant, system.controllers, scen, plant_params=pp, controller_params=cps)
    data = {"time [s]": tr.t[::5], "output [-]": tr["output [-]"][::5] + 0.01}
    return make_problem(system, scen, FREE, {"output [-]": 1.0}, data, TARGETS, gradient)


def _check_against_central_differences(prob, atol):
    z = np.asarray(prob.transform.to_internal(np.array([4.0, 0.4])))
    J = np.asarray(jax.jit(jax.jacfwd(prob.residuals_z))(jnp.asarray(z)))
    res = jax.jit(prob.residuals_z)
    fd = np.empty_like(J)
    for i in range(2):
        e = np.zeros(2)
        e[i] = 1e-5
        fd[:, i] = (np.asarray(res(jnp.asarray(z + e))) - np.asarray(res(jnp.asarray(z - e)))) / 2e-5
    scale = np.max(np.abs(fd), axis=0)
    assert np.all(scale > 0)
    np.testing.assert_allclose(J / scale, fd / scale, atol=atol)
    return J


@pytest.mark.parametrize("gradient, mode", [
    (Gradient(), "fwd"), (Gradient("forward"), "fwd"), (Gradient("reverse"), "rev"),
    (Gradient("reverse", checkpoint=False), "rev"), (Gradient(checkpoint=True), "rev")])
def test_rk4_jacobian_of_every_mode_matches_central_differences(gradient, mode):
    prob = _problem("rk4", gradient)
    assert prob.jacobian_mode == mode
    plan = prob.groups[0].plan
    assert plan.checkpoint == (mode == "rev" and gradient.checkpoint is not False)
    assert plan.lanes == (2 if mode == "fwd" else 1)
    assert set(plan.logged_columns) >= {"output [-]", "control input [-]"} and plan.width < len(plan.columns)
    _check_against_central_differences(prob, 1e-6)


@pytest.mark.parametrize("gradient, atol", [
    (Gradient("forward"), 1e-5),
    # ~20 s each; the default (recursive) is also tests/test_fit_adjoint.py's
    pytest.param(Gradient(), 1e-5, marks=pytest.mark.slow),
    pytest.param(Gradient("reverse", adjoint="backsolve"), 1e-4, marks=pytest.mark.slow)])
def test_diffrax_adjoints_match_central_differences(gradient, atol):
    prob = _problem("tsit5", gradient)
    adjoint = prob.groups[0].plan.solver.adjoint
    assert adjoint == ("forward" if gradient.method == "forward" else gradient.adjoint or "recursive")
    assert prob.jacobian_mode == ("fwd" if gradient.method == "forward" else "rev")
    _check_against_central_differences(prob, atol)


def test_options_are_checked_against_each_other_and_the_solver():
    with pytest.raises(ParameterError, match="options.checkpoint"):
        Gradient("forward", checkpoint=False)
    with pytest.raises(ParameterError, match="options.gradient.*sideways"):
        Gradient("sideways")
    with pytest.raises(ParameterError, match=r"options.adjoint.*diffrax.*rk4"):
        _problem("rk4", Gradient(adjoint="backsolve"))

"""Fits through diffrax's adaptive solvers: gradients by reverse mode through its adjoint.

diffrax's default adjoint, ``RecursiveCheckpointAdjoint`` (checkpointed reverse mode, discretise-then-optimise),
is a ``custom_vjp``: forward mode cannot pass it, so a fit whose scenario runs on ``tsit5``/``dopri5``/
``kvaerno5`` takes its Jacobian in reverse mode by default (:func:`h2loop.fitting.gradient.dense_jvp`,
``mode="rev"``; the other adjoints: tests/test_fit_gradient.py).
Oracles: central finite differences of the residuals of the adaptive run (the step-size controller makes them
smooth only to about its tolerance, so the comparison is to 1e-5 of each column's scale), and recovery of known
parameters from data the model produced.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop.fitting import Stat, Target, fit_system
from h2loop.fitting.problem import make_problem
from h2loop.io.scenario_file import load_scenario
from h2loop.run import prepare
from h2loop.sim import simulate

KEYS = ("plant.time_constant", "controller.ki")
TRUTH = {"plant.time_constant": 5.0, "controller.ki": 0.5}


def _setup(solver):
    spec = load_scenario("scenarios/first_order_pi.toml", {"simulation.solver": solver,
                                                             "simulation.duration": 6.0})
    system, scen = prepare(spec)
    pp, cps = system.values_for(TRUTH)
    tr = simulate(system.plant, system.controllers, scen, plant_params=pp, controller_params=cps)
    data = {"time [s]": tr.t[::5], "output [-]": tr["output [-]"][::5]}
    return system, scen, data


@pytest.mark.parametrize("solver", ["tsit5", pytest.param("kvaerno5", marks=pytest.mark.slow)])
def test_gradient_through_diffrax_adjoint_matches_central_differences(solver):
    system, scen, data = _setup(solver)
    free = {"plant.time_constant": (4.0, 0.5, 50.0), "controller.ki": (0.4, 0.01, 10.0)}
    targets = {"mean": Target(Stat("output [-]", "mean", (1.0, 6.0)), 0.0),
               "peak u": Target(Stat("control input [-]", "max"), 0.0)}
    prob = make_problem(system, scen, free, {"output [-]": 1.0}, data, targets)
    assert prob.jacobian_mode == "rev"
    theta = np.array([4.0, 0.4])
    J = np.asarray(jax.jit(jax.jacrev(prob.residuals))(jnp.asarray(theta)))
    res = jax.jit(prob.residuals)
    fd = np.empty_like(J)
    for i in range(2):
        e = np.zeros(2)
        e[i] = 1e-4 * theta[i]
        fd[:, i] = (np.asarray(res(jnp.asarray(theta + e))) - np.asarray(res(jnp.asarray(theta - e)))) / (2 * e[i])
    scale = np.max(np.abs(fd), axis=0)
    assert np.all(scale > 0)
    np.testing.assert_allclose(J / scale, fd / scale, atol=1e-5)
    # the fit's own Jacobian rule (reverse mode, dense) gives the same matrix in the internal variables
    z = prob.transform.to_internal(theta)
    Jz = np.asarray(jax.jit(jax.jacfwd(prob.residuals_z))(jnp.asarray(z)))
    dtheta = np.asarray(jax.vmap(jax.grad(prob.transform.to_physical_1))(jnp.asarray(z), jnp.arange(2)))
    np.testing.assert_allclose(Jz / dtheta / scale, J / scale, atol=1e-10)


@pytest.mark.slow  # compiling the vmapped Levenberg-Marquardt loop around diffrax's adjoint: minutes
def test_fit_through_diffrax_recovers_known_parameters():
    system, scen, data = _setup("tsit5")
    free = {"plant.time_constant": (3.0, 0.5, 50.0), "controller.ki": (0.8, 0.01, 10.0)}
    res = fit_system(system, scen, data, free, {"output [-]": 1.0}, rtol=1e-10, atol=1e-12)
    assert res.status == "converged"
    np.testing.assert_allclose(res.values, [TRUTH[k] for k in KEYS], rtol=1e-5)

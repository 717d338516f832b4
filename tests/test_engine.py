"""The hybrid engine against exact solutions.

Oracles: the exact zero-order-hold discretisation of an LTI plant (matrix exponential); the analytic
closed-loop recurrence of a sampled PI loop around a first-order lag; scipy's solve_ivp at tight tolerance;
RK4's theoretical convergence order 4.
"""

import jax.numpy as jnp
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

import h2loop
from h2loop.controllers import PID, StateFeedback
from h2loop.core import AbstractPlant, Scenario, SolverOptions, Step, variables
from h2loop.models import LinearPlant

A = np.array([[0.0, 1.0], [-2.0, -0.5]])
B = np.array([[0.0], [1.0]])
K = np.array([[1.2, 0.7]])


def _zoh_exact(A, B, K, x0, T, n):
    """x_{k+1} = Ad x_k + Bd u_k with u_k = -K x_k (exact ZOH discretisation by the matrix exponential)."""
    nx, nu = B.shape
    M = scipy.linalg.expm(np.block([[A, B], [np.zeros((nu, nx + nu))]]) * T)
    Ad, Bd = M[:nx, :nx], M[:nx, nx:]
    xs = [x0]
    for _ in range(n):
        xs.append(Ad @ xs[-1] - Bd @ (K @ xs[-1]))
    return np.array(xs)


@pytest.mark.parametrize("method,opts", [("rk4", dict(step=0.1 / 64)),
                                         ("tsit5", dict(rtol=1e-13, atol=1e-15)),
                                         ("dopri5", dict(rtol=1e-13, atol=1e-15))])
def test_lti_zoh_state_feedback_equals_matrix_exponential(method, opts):
    """Oracle: exact ZOH discretisation (expm) of dx/dt = Ax + Bu under u_k = -K x_k; agreement 1e-10."""
    plant = LinearPlant(A, B, states=["p", "v"], inputs=["u"])
    ctrl = StateFeedback(K, ["p", "v"], ["u"], sample_time=0.1)
    sc = Scenario(5.0, initial_state={"p": 1.0, "v": -0.5}, solver=SolverOptions(method, **opts))
    tr = h2loop.simulate(plant, ctrl, sc)
    exact = _zoh_exact(A, B, K, np.array([1.0, -0.5]), 0.1, 50)
    got = np.stack([tr["p"], tr["v"]], axis=1)
    np.testing.assert_allclose(got, exact, rtol=0, atol=1e-10)
    np.testing.assert_allclose(tr["u"], -(exact @ K.T)[:, 0], atol=1e-10)


def test_sampled_pi_on_first_order_lag_matches_analytic_recurrence():
    """Oracle: the analytic closed loop of a ZOH PI loop, x_{n+1} = a x_n + K(1-a) u_n, a = exp(-T/tau)."""
    Kp, Ki, Kg, tau, T, r = 1.5, 0.5, 2.0, 5.0, 0.1, 1.0
    plant = LinearPlant([[-1 / tau]], [[Kg / tau]], states=["y"], inputs=["u"])
    ctrl = PID("y", "r", "u", T, kp=Kp, ki=Ki)
    sc = Scenario(30.0, {"r": r}, solver=SolverOptions("rk4", step=T / 200))
    tr = h2loop.simulate(plant, ctrl, sc)
    a = np.exp(-T / tau)
    # state z = (y, I); closed loop z_{n+1} = Phi z_n + gamma r, solved by eigendecomposition (powers of Phi)
    Phi = np.array([[a - Kg * (1 - a) * Kp, Kg * (1 - a) * Ki], [-T, 1.0]])
    gam = np.array([Kg * (1 - a) * Kp, T]) * r
    zss = np.linalg.solve(np.eye(2) - Phi, gam)
    lam, V = np.linalg.eig(Phi)
    c = np.linalg.solve(V, -zss)
    n = np.arange(301)
    z = (V @ (c[:, None] * lam[:, None] ** n[None, :])).real.T + zss
    np.testing.assert_allclose(tr["y"], z[:, 0], atol=1e-9)
    np.testing.assert_allclose(tr["u"], Kp * (r - z[:, 0]) + Ki * z[:, 1], atol=1e-9)
    assert abs(tr["y"][-1] - r) < 1e-3


class Pendulum(AbstractPlant):
    """Damped pendulum with torque input: a nonlinear test plant."""

    params: dict
    states: tuple = variables(("angle", "rad"), ("rate", "rad/s"))
    inputs: tuple = variables(("torque", "N*m"))
    outputs: tuple = variables(("energy", "J"))

    def f(self, t, x, u, p):
        return jnp.stack([x[1], -p["g"] * jnp.sin(x[0]) - p["c"] * x[1] + u[0] + 0.3 * jnp.cos(2 * t)])

    def g(self, t, x, u, p):
        return jnp.stack([0.5 * x[1] ** 2 + p["g"] * (1 - jnp.cos(x[0]))])

    def initial_state(self, p):
        return jnp.array([2.5, 0.0])


PEND = Pendulum({"g": 9.81, "c": 0.1})


@pytest.mark.parametrize("method", ["tsit5", "dopri5", "kvaerno5"])
def test_adaptive_solvers_match_solve_ivp(method):
    """Oracle: scipy solve_ivp (DOP853, rtol 1e-12) of the same nonlinear ODE with the input held."""
    sc = Scenario(4.0, {"torque": 0.2}, tick=0.5, solver=SolverOptions(method, rtol=1e-10, atol=1e-12,
                                                                       max_steps=100_000))
    tr = h2loop.simulate(PEND, None, sc)
    ref = scipy.integrate.solve_ivp(
        lambda t, x: [x[1], -9.81 * np.sin(x[0]) - 0.1 * x[1] + 0.2 + 0.3 * np.cos(2 * t)],
        (0, 4.0), [2.5, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=tr.t)
    tol = 1e-7 if method == "kvaerno5" else 1e-8
    np.testing.assert_allclose(tr["angle"], ref.y[0], atol=tol)
    np.testing.assert_allclose(tr["rate"], ref.y[1], atol=tol)


def test_rk4_convergence_order_is_four():
    """Oracle: RK4's global error is O(h^4); the order fitted by regression over five step sizes is 4 ± 0.3."""
    ref = scipy.integrate.solve_ivp(
        lambda t, x: [x[1], -9.81 * np.sin(x[0]) - 0.1 * x[1] + 0.2 + 0.3 * np.cos(2 * t)],
        (0, 2.0), [2.5, 0.0], method="DOP853", rtol=1e-13, atol=1e-14).y[:, -1]
    hs = np.array([0.025, 0.0125, 0.00625, 0.003125, 0.0015625])
    errs = []
    for h in hs:
        sc = Scenario(2.0, {"torque": 0.2}, tick=0.1, solver=SolverOptions("rk4", step=h))
        tr = h2loop.simulate(PEND, None, sc)
        errs.append(np.linalg.norm([tr["angle"][-1] - ref[0], tr["rate"][-1] - ref[1]]))
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert abs(order - 4.0) < 0.3, (order, errs)


def test_batch_equals_loop_of_single_runs():
    """Oracle: N single runs; a vmapped batch over plant and controller parameters agrees to 1e-12."""
    plant = LinearPlant([[-0.2]], [[0.4]], states=["y"], inputs=["u"])
    ctrl = PID("y", "r", "u", 0.1, kp=1.0, ki=0.3, u_min=-2.0, u_max=2.0)
    sc = Scenario(20.0, {"r": Step(1.0, 0.0, 1.5)}, solver=SolverOptions("rk4", step=0.02), log_interval=0.5)
    rng = np.random.default_rng(0)
    pps = [dict(plant.params, A=jnp.array([[-rng.uniform(0.1, 1.0)]])) for _ in range(6)]
    cps = [dict(ctrl.params, kp=jnp.asarray(rng.uniform(0.2, 3.0))) for _ in range(6)]
    b = h2loop.batch(plant, ctrl, sc, plant_params=h2loop.sim.stack(pps),
                     controller_params=h2loop.sim.stack(cps))
    assert b.batch_size == 6 and np.all(b.status == 0)
    for i in range(6):
        s = h2loop.simulate(plant, ctrl, sc, plant_params=pps[i], controller_params=cps[i])
        for name in s.names:
            np.testing.assert_allclose(b.design(i)[name], s[name], rtol=0, atol=1e-12)

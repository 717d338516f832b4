"""The solver objects (h2loop.sim.solvers): one interface, used inside and outside the engine.

Oracles: the Rosenbrock order conditions (Hairer & Wanner IV, Table 7.1); the matrix exponential (exact
solution of a linear plant with held inputs); scipy's solve_ivp BDF at rtol 1e-10 on the reformer.
"""

import dataclasses
import typing

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from h2loop import params
from h2loop.core import SOLVERS, AbstractSolver, ParameterError, Scenario, SolverOptions, SolverStatus, Step
from h2loop.models import LinearPlant
from h2loop.sim import simulate, status_message
from h2loop.sim.solvers import (
    BY_NAME,
    RK4,
    ROS3,
    ROS3_TABLEAU,
    ROS34PW2,
    ROS34PW2_TABLEAU,
    Dopri5,
    Kvaerno5,
    Tsit5,
    from_options,
)
from h2loop.systems.reformer import make_plant

A = np.array([[-1.0, 0.0], [49.0, -50.0]])
B = np.array([[1.0], [0.0]])


@pytest.mark.parametrize("tab", [ROS3_TABLEAU, ROS34PW2_TABLEAU], ids=lambda t: t.name)
def test_rosenbrock_tableaus_satisfy_their_order_conditions(tab):
    """Oracle: the order conditions of Rosenbrock methods up to order 3 (b) and 2 (embedded b̂), HW IV.7."""
    res = tab.residuals()
    assert len(res) == 2 + 4 + 2  # consistency of α_i, γ_i; b: orders 1, 2, 3 (two trees); b̂: orders 1, 2
    assert max(abs(r) for r in res.values()) < 1e-13
    m = list(tab.m)
    m[1] *= 1 + 1e-9  # one wrong digit
    with pytest.raises(ParameterError, match="order-condition"):
        dataclasses.replace(tab, m=tuple(m))


def _fixed_steps(tab, h, n, W):
    """``n`` steps of ``h`` of the tableau's stage formula (as the solvers run it) with the matrix ``W(x)``."""
    A_, C_, m, _, _, _ = tab.dense()
    x = np.array([1.0, 0.5])
    for _ in range(n):
        M, K = np.eye(2) / (h * tab.gamma) - W(x), np.zeros((tab.stages, 2))
        for i in range(tab.stages):
            K[i] = np.linalg.solve(M, _fnl(x + A_[i] @ K) + (C_[i] @ K) / h)
        x = x + m @ K
    return x


def _fnl(x):
    return np.array([-x[0] ** 2 + np.sin(x[1]), -2 * x[1] + x[0] * x[1]])


def _jnl(x):
    return np.array([[-2 * x[0], np.cos(x[1])], [x[1], -2 + x[0]]])


@pytest.mark.parametrize("W", [_jnl, lambda x: 0.5 * _jnl(x) + 0.3 * np.eye(2), lambda x: np.zeros((2, 2))],
                         ids=["exact", "scaled", "zero"])
def test_ros34pw2_keeps_order_3_with_any_matrix_in_place_of_the_jacobian(W):
    """Oracle: the observed convergence order (log2 of the error ratio at halved steps) of a nonlinear ODE on
    [0, 1] against a fine exact-Jacobian run: 3 for the W-method whatever ``W`` (Rang & Angermann 2005), which
    is why it may keep an old Jacobian; ROS3 (a Rosenbrock, not a W-method) falls to order 1 with a wrong one."""
    ref = _fixed_steps(ROS34PW2_TABLEAU, 1 / 4096, 4096, _jnl)
    err = [np.abs(_fixed_steps(ROS34PW2_TABLEAU, 1 / n, n, W) - ref).max() for n in (32, 64, 128)]
    assert all(2.9 < np.log2(err[i] / err[i + 1]) < 3.2 for i in range(2))
    if W is not _jnl:
        e3 = [np.abs(_fixed_steps(ROS3_TABLEAU, 1 / n, n, W) - ref).max() for n in (64, 128)]
        assert np.log2(e3[0] / e3[1]) < 1.2


def test_every_scenario_file_name_maps_to_a_solver_class():
    """Oracle: core.SOLVERS is the vocabulary of scenario files; each name builds the solver named so."""
    assert set(BY_NAME) == set(SOLVERS)
    for name in SOLVERS:
        s = from_options(SolverOptions(name, rtol=1e-7))
        assert isinstance(s, AbstractSolver) and s.name == name
    assert from_options(SolverOptions("rk4", step=0.01)) == RK4(0.01)
    assert from_options(ROS3(1e-5)) == ROS3(1e-5)


def test_status_messages_say_what_to_do():
    """Oracle: every SolverStatus has a message; status_message maps the codes batch() returns."""
    assert SolverStatus.OK.message == "ok" == status_message(0)
    assert "max_steps" in SolverStatus.STEP_LIMIT.message and "NaN" in status_message(2)


def _exact(x0, us, dt):
    xs, x = [], np.asarray(x0)
    for u in us:
        M = scipy.linalg.expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
        x = M[:2, :2] @ x + M[:2, 2:] @ np.atleast_1d(u)
        xs.append(x)
    return np.array(xs)


SOLVER_OBJECTS = [RK4(1e-3), Tsit5(1e-10, 1e-12), Dopri5(1e-10, 1e-12), Kvaerno5(1e-10, 1e-12),
                  ROS3(1e-9, 1e-12), ROS3(1e-9, 1e-12, carry=False), ROS34PW2(1e-9, 1e-12)]


@pytest.mark.parametrize("solver", SOLVER_OBJECTS, ids=lambda s: f"{type(s).__name__}-{getattr(s, 'carry', '')}")
def test_solver_advances_any_plant_outside_the_engine(solver):
    """Oracle: the matrix exponential of dx/dt = Ax + Bu with u held per interval (exact ZOH), 1e-7.

    The calls a composite plant makes per component: init once, then advance interval by interval, the input
    changing between intervals (and held for several), the solver state threaded through.
    """
    plant = LinearPlant(A, B, np.eye(2), inputs=[("u", "-")])
    p = plant.params
    us = [1.0, 1.0, 1.0, -0.5, -0.5, 2.0, 2.0, 2.0]
    dt = 0.25
    adv = eqx.filter_jit(lambda t0, x, u, s: solver.advance(plant, t0, dt, x, u, p, s))
    x = jnp.array([0.3, -0.2])
    s = solver.init(plant, 0.0, x, jnp.array([us[0]]), p)
    xs = []
    for k, u in enumerate(us):
        x, s, st = adv(jnp.asarray(k * dt), x, jnp.array([u]), s)
        assert int(st) == SolverStatus.OK
        xs.append(np.asarray(x))
    np.testing.assert_allclose(np.array(xs), _exact([0.3, -0.2], us, dt), rtol=1e-7, atol=1e-9)


def test_ros3_carried_state_continues_and_restarts_when_the_caller_changes_x():
    """Oracle: the matrix exponential. With u held the carried solver steps past an interval's end (its state
    lies ahead of the returned time); a state changed by the caller restarts it from that state."""
    plant = LinearPlant(A, B, np.eye(2), inputs=[("u", "-")])
    p, solver, u = plant.params, ROS3(1e-9, 1e-12), jnp.array([1.0])
    adv = eqx.filter_jit(lambda t0, x, s: solver.advance(plant, t0, 0.05, x, u, p, s))
    x = jnp.array([0.3, -0.2])
    s = solver.init(plant, 0.0, x, u, p)
    ahead = []
    for k in range(40):
        x, s, _ = adv(jnp.asarray(k * 0.05), x, s)
        ahead.append(float(s.t) > float(s.t_out) + 1e-9)
    assert any(ahead)  # it stepped past an interval's end and interpolated
    np.testing.assert_allclose(x, _exact([0.3, -0.2], [1.0] * 40, 0.05)[-1], rtol=1e-7)
    x2, _, _ = adv(jnp.asarray(2.0), x + jnp.array([0.1, 0.0]), s)
    np.testing.assert_allclose(x2, _exact(np.asarray(x) + [0.1, 0.0], [1.0], 0.05)[-1], rtol=1e-7)


def test_ros3_carried_equals_restarted_and_scipy_on_the_reformer():
    """Oracle: scipy solve_ivp BDF (exact Jacobian, rtol 1e-10) on the 76-state reformer (4 nodes per stage),
    +10 % ethanol step, 1 s ticks over 30 s; the carried and the restarted ROS3 and ROS34PW2 (Jacobian kept
    over steps and ticks, by differences and exact) agree with it and the two ROS3 with each other."""
    plant = make_plant(params.load("garcia2012").with_overrides({"plant.nodes": 4, "plant.layout": "285"}))
    p = plant.params
    u0 = np.asarray(plant.nominal_inputs(p))
    sig = {v.name: float(u0[i]) for i, v in enumerate(plant.inputs)}
    sig["F_E"] = Step(0.0, u0[0], 1.1 * u0[0])
    u = jnp.asarray(u0 * np.array([1.1, 1, 1, 1, 1, 1]))
    fj = jax.jit(lambda z: plant.f(0.0, z, u, p))
    jj = jax.jit(jax.jacfwd(lambda z: plant.f(0.0, z, u, p)))
    x0 = np.asarray(plant.initial_state(p))
    ref = solve_ivp(lambda t, z: np.asarray(fj(z)), (0, 30), x0, method="BDF", rtol=1e-10, atol=1e-15,
                    jac=lambda t, z: np.asarray(jj(z)), t_eval=np.arange(31.0)).y.T
    runs = {}
    for key, solver in ((True, ROS3(1e-8, 1e-13)), (False, ROS3(1e-8, 1e-13, carry=False)),
                        ("W", ROS34PW2(1e-8, 1e-13)), ("W exact", ROS34PW2(1e-8, 1e-13, jacobian="exact"))):
        tr = simulate(plant, None, Scenario(30.0, sig, solver=solver, tick=1.0))
        runs[key] = np.stack([tr[v.label] for v in plant.states], axis=1)
    scale = np.abs(ref).max(axis=0)
    for carry, xs in runs.items():
        assert np.max(np.abs(xs - ref) / scale) < 2e-6, carry
    assert np.max(np.abs(runs[True] - runs[False]) / scale) < 2e-6


class _OwnTicks(LinearPlant):
    """A lag that advances itself over a tick exactly (x1 = e^{-dt} x + (1 - e^{-dt}) u): a plant with its own
    tick scheme, declared on the base class's capability ``own_ticks``."""

    own_ticks: typing.ClassVar[bool] = True

    def tick_advance(self, signals, batched=False):
        def advance(t0, dt, x, u, p):
            a = jnp.exp(-dt)
            return a * x + (1.0 - a) * u, jnp.asarray(0)

        return advance


def test_a_plant_with_its_own_tick_scheme_runs_only_on_cosim():
    """Oracle: the exact discrete lag (ZOH input), x(t) = 1 − e^{−t} under a unit step; the capability is declared
    (``own_ticks``), not probed: a plain plant on ``cosim`` and an own-ticks plant on RK4 are refused."""
    names = {"states": [("x", "-")], "inputs": [("u", "-")]}
    plant = _OwnTicks([[-1.0]], [[1.0]], **names)
    sc = Scenario(5.0, {"u": Step(0.0, 0.0, 1.0)}, solver=SolverOptions("cosim"), log_interval=1.0)
    tr = simulate(plant, None, sc)
    np.testing.assert_allclose(np.asarray(tr["x [-]"]), 1.0 - np.exp(-np.arange(6.0)), rtol=1e-14, atol=1e-15)
    assert not LinearPlant.own_ticks
    with pytest.raises(ParameterError, match="cosim"):
        simulate(plant, None, dataclasses.replace(sc, solver=SolverOptions("rk4", 0.1)))
    with pytest.raises(ParameterError, match="own tick scheme"):
        simulate(LinearPlant([[-1.0]], [[1.0]], **names), None, sc)

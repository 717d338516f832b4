"""Decentralised MIMO PI (h2loop.controllers.decentralized), spec reformer.md §15."""

import numpy as np
import pytest

from h2loop.controllers import PID
from h2loop.controllers.decentralized import DecentralizedPI, Loop
from h2loop.core import ParameterError, Scenario, Step, Variable
from h2loop.models import LinearPlant
from h2loop.sim import simulate


def _ctrl(kp=(2.0, -0.5), ki=(0.3, -0.1), lim=((-1.0, 3.0), (-2.0, 2.0))):
    return DecentralizedPI(
        [
            Loop("y1", "r1", Variable("u1", "-"), kp[0], ki[0], 1.0, *lim[0]),
            Loop("y2", "r2", Variable("u2", "-"), kp[1], ki[1], 0.0, *lim[1]),
        ],
        0.5,
    )


def test_one_tick_follows_the_parallel_sampled_law():
    """Oracle: hand computation of u_k = u_nom + Kp e_k + I_k, I_{k+1} = I_k + Ki Ts e_k (spec §15)."""
    c = _ctrl()
    p = c.params
    s = c.init(p)
    y, r = {"y1": 0.2, "y2": 0.1}, {"r1": 0.5, "r2": 0.3}
    u, s = c.step(0.0, y, r, s, p)
    e = np.array([0.3, 0.2])
    assert float(u["u1"]) == pytest.approx(1.0 + 2.0 * e[0])
    assert float(u["u2"]) == pytest.approx(0.0 - 0.5 * e[1])
    u, s = c.step(0.5, y, r, s, p)
    assert float(u["u1"]) == pytest.approx(1.0 + 2.0 * e[0] + 0.3 * 0.5 * e[0])
    assert float(u["u2"]) == pytest.approx(0.0 - 0.5 * e[1] - 0.1 * 0.5 * e[1])


def test_bumpless_start():
    """Oracle: definition (zero error at the operating point -> u = u_nom, also before the first tick)."""
    c = _ctrl()
    p = c.params
    assert {k: float(v) for k, v in c.initial_output(p).items()} == {"u1": 1.0, "u2": 0.0}
    s = c.init(p)
    for k in range(5):
        u, s = c.step(0.5 * k, {"y1": 1.0, "y2": -1.0}, {"r1": 1.0, "r2": -1.0}, s, p)
    assert float(u["u1"]) == 1.0 and float(u["u2"]) == 0.0


def test_conditional_integration_holds_the_integrator_at_a_limit():
    """Oracle: hand computation: with u at u_max and e > 0 the integral stays, and it resumes when e < 0."""
    c = _ctrl(kp=(10.0, 1.0), ki=(1.0, 1.0))
    p = c.params
    s = c.init(p)
    for _ in range(4):
        u, s = c.step(0.0, {"y1": 0.0, "y2": 0.0}, {"r1": 1.0, "r2": 0.0}, s, p)
    assert float(u["u1"]) == 3.0
    assert float(s[0][0]) == 0.0  # held: 1 + 10·1 > 3 and e·ki > 0
    u, s = c.step(0.0, {"y1": 2.0, "y2": 0.0}, {"r1": 1.0, "r2": 0.0}, s, p)
    assert float(u["u1"]) == pytest.approx(-1.0)  # 1 − 10 clipped at −1: now winding the other way
    assert float(s[0][0]) == 0.0


def test_equals_two_siso_pid_loops_in_closed_loop():
    """Oracle: an independent wiring of the same law, two SISO :class:`PID` controllers, on a 2×2 plant."""
    A = np.array([[-0.5, 0.1], [0.2, -0.8]])
    plant = LinearPlant(
        A,
        np.eye(2),
        np.eye(2),
        states=[("y1", "-"), ("y2", "-")],
        inputs=[("u1", "-"), ("u2", "-")],
        outputs=[("m1", "-"), ("m2", "-")],
    )
    sc = Scenario(20.0, {"r1": Step(1.0, 0.0, 3.0), "r2": Step(5.0, 0.0, -0.5)})
    mimo = _ctrl(kp=(0.8, 0.6), ki=(0.4, 0.3), lim=((-1.0, 2.0), (-2.0, 2.0)))
    sisos = [
        PID("y1", "r1", Variable("u1", "-"), 0.5, kp=0.8, ki=0.4, u0=1.0, u_min=-1.0, u_max=2.0),
        PID("y2", "r2", Variable("u2", "-"), 0.5, kp=0.6, ki=0.3, u0=0.0, u_min=-2.0, u_max=2.0),
    ]
    a = simulate(plant, mimo, sc)
    b = simulate(plant, sisos, sc)
    for col in ("y1 [-]", "y2 [-]", "u1 [-]", "u2 [-]"):
        np.testing.assert_allclose(a[col], b[col], rtol=1e-12, atol=1e-14)
    assert np.max(a["u1 [-]"]) == pytest.approx(2.0)  # the limit was active: anti-windup exercised


def test_bad_loops_raise():
    """Oracle: boundary validation names the parameter and its valid range."""
    with pytest.raises(ParameterError, match="u_nom"):
        Loop("y", "r", "u", 1.0, 0.1, 5.0, 0.0, 1.0)
    with pytest.raises(ParameterError, match="kp"):
        Loop("y", "r", "u", float("nan"), 0.1, 0.5)
    with pytest.raises(ParameterError, match="sample_time"):
        DecentralizedPI([Loop("y", "r", "u", 1.0, 0.1, 0.5)], 0.0)
    with pytest.raises(ParameterError, match="distinct"):
        DecentralizedPI([Loop("y", "r", "u", 1.0, 0.1, 0.5), Loop("z", "r", "u", 1.0, 0.1, 0.5)], 1.0)

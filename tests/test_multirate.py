"""Several controllers with different sample times on one plant (a 10 ms filter, a 10 ms PI, a 1 s supervisor).

Oracle: the zero-order-hold definition — the slow controller's output changes only at multiples of its sample
time, and a cascade reads the upstream output held since its last tick; a hand-written loop of the same
difference equations gives identical numbers.
"""

import equinox as eqx
import jax.numpy as jnp
import numpy as np

import h2loop
from h2loop.controllers import PID
from h2loop.core import AbstractController, Scenario, SolverOptions, Variable
from h2loop.models import LinearPlant


class Supervisor(AbstractController):
    """Every second, raises the set-point by 0.1 until 1.0 (a supervisory loop)."""

    params: dict
    sample_time: float = eqx.field(static=True, default=1.0)
    outputs: tuple = eqx.field(static=True, default=(Variable("setpoint", "-"),))

    def init(self, p):
        return jnp.zeros(())

    def step(self, t, y, r, state, p):
        sp = jnp.minimum(state + 0.1, 1.0)
        return {"setpoint": sp}, sp


class Filter(AbstractController):
    """First-order filter of the measurement, 10 ms: m_k = m_{k-1} + a (y_k - m_{k-1})."""

    params: dict
    sample_time: float = eqx.field(static=True, default=0.01)
    outputs: tuple = eqx.field(static=True, default=(Variable("filtered", "-"),))

    def init(self, p):
        return jnp.zeros(())

    def step(self, t, y, r, state, p):
        m = state + p["a"] * (y["y"] - state)
        return {"filtered": m}, m


def test_three_rates_hold_and_cascade():
    plant = LinearPlant([[-1.0]], [[1.0]], states=["y"], inputs=["u"])
    ctrls = [Supervisor({}), Filter({"a": 0.2}),
             PID("filtered", "setpoint", "u", 0.01, kp=2.0, ki=1.0, u_min=-5, u_max=5)]
    T = 0.01
    sc = Scenario(5.0, solver=SolverOptions("rk4", step=T / 4))
    tr = h2loop.simulate(plant, ctrls, sc)
    sp = tr["setpoint"]
    t = tr.t
    changes = t[1:][np.diff(sp) != 0]
    np.testing.assert_allclose(changes, [1.0, 2.0, 3.0, 4.0, 5.0], atol=1e-12)  # t = 5 s is the last tick
    # hand-written loop of the same difference equations, exact ZOH for dy/dt = -y + u
    a = np.exp(-T)
    y, m, I, s, us = 0.0, 0.0, 0.0, 0.0, []
    for n in range(501):
        if n % 100 == 0:
            s = min(s + 0.1, 1.0)
        m = m + 0.2 * (y - m)
        e = s - m
        v = 2.0 * e + 1.0 * I
        u = min(max(v, -5), 5)
        if not ((v > 5 and e > 0) or (v < -5 and e < 0)):
            I += T * e
        us.append(u)
        y = a * y + (1 - a) * u
    np.testing.assert_allclose(tr["u"], us, atol=2e-10)

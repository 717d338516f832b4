"""Tests of h2loop.analysis.operating_point: equilibria of nonlinear plants, fixed outputs, failures."""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.optimize

from h2loop.analysis import find_operating_point
from h2loop.core import AbstractPlant, ParameterError, SimulationError, UnknownNameError, variables

G = 9.81


class TwoTanks(AbstractPlant):
    """Two gravity-drained tanks in series, ``A_i dh_i/dt = q_in,i − a_i sqrt(2 g h_i)``; q2 feeds tank 2."""

    params: dict = eqx.field(default_factory=lambda: {"A": jnp.array([1.0, 0.5]),
                                                      "a": jnp.array([0.01, 0.02])})
    states: tuple = eqx.field(static=True, default=variables(("h1", "m"), ("h2", "m")))
    inputs: tuple = eqx.field(static=True, default=variables(("q1", "m^3/s"), ("q2", "m^3/s")))
    outputs: tuple = eqx.field(static=True, default=variables(("outflow", "m^3/s")))

    def f(self, t, x, u, p):
        q = p["a"] * jnp.sqrt(2 * G * jnp.maximum(x, 0.0))
        return jnp.stack([(u[0] - q[0]) / p["A"][0], (q[0] + u[1] - q[1]) / p["A"][1]])

    def g(self, t, x, u, p):
        return (p["a"][1] * jnp.sqrt(2 * G * jnp.maximum(x[1], 0.0)))[None]

    def initial_state(self, p):
        return jnp.array([1.0, 1.0])


class CSTR(AbstractPlant):
    """Exothermic CSTR (Seborg et al., Process Dynamics and Control, Example 2.5 data; time in min).

    ``dC/dt = q/V (C_f − C) − k0 e^{−E/RT} C``,
    ``dT/dt = q/V (T_f − T) + (−ΔH)/(ρ c_p) k0 e^{−E/RT} C + UA/(V ρ c_p) (T_c − T)``.
    """

    params: dict = eqx.field(default_factory=lambda: dict(
        V=100.0, Cf=1.0, Tf=350.0, k0=7.2e10, EoR=8750.0, dH=-5e4, rho=1000.0, cp=0.239, UA=5e4))
    states: tuple = eqx.field(static=True, default=variables(("C", "mol/L"), ("T", "K")))
    inputs: tuple = eqx.field(static=True, default=variables(("q", "L/min"), ("Tc", "K")))
    outputs: tuple = eqx.field(static=True, default=variables(("rate", "mol/L/min")))

    def f(self, t, x, u, p):
        C, T = x
        r = p["k0"] * jnp.exp(-p["EoR"] / T) * C
        dC = u[0] / p["V"] * (p["Cf"] - C) - r
        dT = (u[0] / p["V"] * (p["Tf"] - T) - p["dH"] / (p["rho"] * p["cp"]) * r
              + p["UA"] / (p["V"] * p["rho"] * p["cp"]) * (u[1] - T))
        return jnp.stack([dC, dT])

    def g(self, t, x, u, p):
        return (p["k0"] * jnp.exp(-p["EoR"] / x[1]) * x[0])[None]


def test_cstr_equilibrium_against_scipy_root():
    """Oracle: scipy.optimize.root (MINPACK hybrd) on the same right-hand side."""
    plant = CSTR()
    u0 = np.array([100.0, 300.0])
    op = find_operating_point(plant, u0, [0.5, 350.0])
    ref = scipy.optimize.root(lambda x: np.asarray(plant.f(0.0, jnp.asarray(x), u0, plant.params)),
                              [0.5, 350.0], tol=1e-14)
    assert ref.success and op.converged
    np.testing.assert_allclose(op.x, ref.x, rtol=1e-10)
    assert op.residual <= 1e-10
    assert op.y[0] == pytest.approx(100.0 / 100.0 * (1.0 - op.x[0]), rel=1e-9)  # mass balance: r = q/V (Cf−C)


def test_two_tanks_analytic_equilibrium_and_names():
    """Oracle: analytic steady state h1 = (q1/a1)²/2g, h2 = ((q1+q2)/a2)²/2g, outflow = q1 + q2."""
    plant = TwoTanks()
    op = find_operating_point(plant, [0.02, 0.01])
    np.testing.assert_allclose(op.x, [(0.02 / 0.01) ** 2 / (2 * G), (0.03 / 0.02) ** 2 / (2 * G)], rtol=1e-10)
    assert op.y[0] == pytest.approx(0.03, rel=1e-10)
    d = op.as_dict()
    assert d["h1 [m]"] == op.x[0] and d["outflow [m^3/s]"] == op.y[0] and d["q2 [m^3/s]"] == 0.01


def test_fixed_output_solves_for_free_input():
    """Oracle: conservation at steady state, outflow = q1 + q2, so q1 = target − q2; a fixed state h1 gives
    q1 = a1 sqrt(2 g h1)."""
    plant = TwoTanks()
    op = find_operating_point(plant, [0.02, 0.01], fix_outputs={"outflow [m^3/s]": 0.05}, free_inputs=["q1"])
    assert op.u[0] == pytest.approx(0.04, rel=1e-10) and op.u[1] == 0.01
    op = find_operating_point(plant, [0.02, 0.01], fix_outputs={"h1": 0.5}, free_inputs=["q1"])
    assert op.u[0] == pytest.approx(0.01 * np.sqrt(2 * G * 0.5), rel=1e-10)


def test_no_equilibrium_fails_with_a_clear_message():
    """Oracle: dx/dt = u + x² with u > 0 has no real equilibrium, so Newton must fail and say so."""

    class NoRoot(AbstractPlant):
        params: dict = eqx.field(default_factory=dict)
        states: tuple = eqx.field(static=True, default=variables(("x", "-")))
        inputs: tuple = eqx.field(static=True, default=variables(("u", "-")))
        outputs: tuple = eqx.field(static=True, default=())

        def f(self, t, x, u, p):
            return u + x**2

    with pytest.raises(SimulationError, match=r"did not converge.*largest at 'x'"):
        find_operating_point(NoRoot(), [1.0], [0.3], max_iter=20)
    op = find_operating_point(NoRoot(), [1.0], [0.3], max_iter=20, raise_on_failure=False)
    assert not op.converged and op.residual >= 1.0 - 1e-12


def test_bad_arguments():
    """Oracle: the boundary rule — unknown names and bad shapes raise errors that name them."""
    plant = TwoTanks()
    with pytest.raises(UnknownNameError, match="q3"):
        find_operating_point(plant, [0.02, 0.01], free_inputs=["q3"])
    with pytest.raises(UnknownNameError, match="outflw"):
        find_operating_point(plant, [0.02, 0.01], fix_outputs={"outflw": 1.0}, free_inputs=["q1"])
    with pytest.raises(ParameterError, match="u0"):
        find_operating_point(plant, [0.02])
    with pytest.raises(ParameterError, match="x_guess"):
        find_operating_point(plant, [0.02, 0.01], [np.nan, 1.0])

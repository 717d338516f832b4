"""Tests of h2loop.analysis.fopdt and .tuning: FOPDT fits, tuning rules, ultimate cycle, the tuner."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop.analysis import (
    FOPDT,
    fit_fopdt,
    imc,
    ise_plus_effort,
    linearize,
    optimize_pi,
    simc,
    ultimate_gain,
    ziegler_nichols,
    ziegler_nichols_ultimate,
)
from h2loop.core import H2loopError, ParameterError
from h2loop.models.lti import LinearPlant

TRUE = FOPDT(gain=2.5, dead_time=11.0, time_constant=5.4)


@pytest.mark.parametrize("du, y0", [(1.0, 0.0), (-0.3, 6.39e-3)])
def test_least_squares_recovers_synthetic_fopdt(du, y0):
    """Oracle: the analytic FOPDT step response; the fit recovers K, L, T to 1e-8 relative."""
    t = np.linspace(0.0, 120.0, 2401)
    y = TRUE.step_response(t, du=du, y0=y0, t0=5.0)
    m = fit_fopdt(t, y, du=du, t0=5.0)
    assert m.method == "least_squares"
    np.testing.assert_allclose([m.gain, m.dead_time, m.time_constant], [2.5, 11.0, 5.4], rtol=1e-8)


def test_tangent_and_two_point_on_synthetic_fopdt():
    """Oracle: for an exact FOPDT the tangent at the steepest point (just after L) and Smith's 28/63 % times
    give K, L, T back up to the sampling interval dt = 0.01 s."""
    t = np.linspace(0.0, 100.0, 10001)
    y = TRUE.step_response(t)
    for method in ("tangent", "two_point"):
        m = fit_fopdt(t, y, method=method)
        assert m.gain == pytest.approx(2.5, rel=1e-6)  # the last sample is e^{-89/5.4} = 7e-8 short
        assert m.dead_time == pytest.approx(11.0, abs=0.01), method
        assert m.time_constant == pytest.approx(5.4, abs=0.01), method


def test_tangent_on_second_order_lag():
    """Oracle: analytic tangent construction for 1/(s+1)²: y = 1 − (1+t)e^{−t}, inflection at t = 1 with
    slope 1/e, so L = 3 − e and T = e."""
    t = np.linspace(0.0, 40.0, 400001)
    y = 1.0 - (1.0 + t) * np.exp(-t)
    m = fit_fopdt(t, y, method="tangent", y_final=1.0)
    assert m.dead_time == pytest.approx(3.0 - np.e, abs=1e-6)
    assert m.time_constant == pytest.approx(np.e, abs=1e-6)


def test_tuning_rule_tables():
    """Oracle: the published tables — Ogata Tables 8-1 and 8-2 (Ziegler–Nichols), Skogestad 2003 eqs. 21-22
    (SIMC), Rivera, Morari & Skogestad 1986 Table 1 (IMC, Padé delay)."""
    K, L, T = TRUE.gain, TRUE.dead_time, TRUE.time_constant
    g = ziegler_nichols(TRUE, "PI")
    assert (g.kc, g.ti, g.td) == pytest.approx((0.9 * T / (K * L), L / 0.3, 0.0))
    g = ziegler_nichols(TRUE, "PID")
    assert (g.kc, g.ti, g.td) == pytest.approx((1.2 * T / (K * L), 2 * L, 0.5 * L))
    assert ziegler_nichols(TRUE, "P").ki == 0.0
    g = ziegler_nichols_ultimate(8.0, 3.6, "PID")
    assert (g.kc, g.ti, g.td) == pytest.approx((4.8, 1.8, 0.45))
    g = ziegler_nichols_ultimate(8.0, 3.6, "PI")
    assert (g.kc, g.ti) == pytest.approx((3.6, 3.0)) and g.ki == pytest.approx(1.2)
    g = simc(TRUE)  # τc = L: Kc = T/(2KL), Ti = min(T, 8L) = T
    assert (g.kc, g.ti) == pytest.approx((T / (K * 2 * L), T))
    slow = FOPDT(1.0, 1.0, 50.0)  # lag-dominant: Ti = 4(τc + L) = 8
    assert simc(slow).ti == pytest.approx(8.0) and simc(slow, tau_c=3.0).kc == pytest.approx(50.0 / 4.0)
    g = imc(TRUE, lam=20.0)
    assert (g.kc, g.ti) == pytest.approx(((2 * T + L) / (2 * K * 20.0), T + L / 2))
    g = imc(TRUE, lam=20.0, kind="PID")
    assert (g.kc, g.ti, g.td) == pytest.approx(((2 * T + L) / (2 * K * 31.0), T + L / 2, T * L / (2 * T + L)))
    d = g.as_dict()
    assert d["kp"] == g.kc and d["ki"] == pytest.approx(g.kc / g.ti) and d["kd"] == pytest.approx(g.kc * g.td)


def test_ultimate_gain_analytic_cases():
    """Oracle: 1/(s+1)³ has ω180 = √3, Ku = 8 (Routh); e^{−3πs/4}/(s+1) has ω180 = 1, Ku = √2/K; and
    python-control's gain margin of the same rational system."""
    ku, pu = ultimate_gain(([1.0], [1.0, 3.0, 3.0, 1.0]))
    assert ku == pytest.approx(8.0, rel=1e-9) and pu == pytest.approx(2 * np.pi / np.sqrt(3), rel=1e-9)
    ku, pu = ultimate_gain(FOPDT(2.0, 3 * np.pi / 4, 1.0))
    assert ku == pytest.approx(np.sqrt(2) / 2.0, rel=1e-9) and pu == pytest.approx(2 * np.pi, rel=1e-9)
    ku, _ = ultimate_gain(FOPDT(-2.0, 3 * np.pi / 4, 1.0))
    assert ku == pytest.approx(-np.sqrt(2) / 2.0, rel=1e-9)
    # the same lag from a linear system's frequency response (companion realisation of 1/(s+1)^3)
    A = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -3.0, -3.0]]
    lin = linearize(LinearPlant(A, [[0.0], [0.0], [1.0]], [[1.0, 0.0, 0.0]]), np.zeros(3), np.zeros(1))
    assert ultimate_gain(lin)[0] == pytest.approx(8.0, rel=1e-9)
    control = pytest.importorskip("control")
    gm, _, wcg, _ = control.margin(control.tf([1.0], [1.0, 3.0, 3.0, 1.0]))
    assert ultimate_gain(([1.0], [1.0, 3.0, 3.0, 1.0]))[0] == pytest.approx(gm, rel=1e-6)
    with pytest.raises(H2loopError, match="-180"):
        ultimate_gain(([1.0], [1.0, 1.0]))  # a first-order lag never reaches −180°


# -- optimisation tuner: a sampled PI on x_{k+1} = a x_k + b u_k, unit set-point ---------------------------
A_D, B_D, N, TS = 0.9, 0.2, 200, 0.1


def _cost(gains, weight=0.05):
    kp, ki = gains[0], gains[1]

    def tick(c, _):
        x, i = c
        e = 1.0 - x
        u = kp * e + ki * i
        return (A_D * x + B_D * u, i + TS * e), (e, u)

    _, (e, u) = jax.lax.scan(tick, (0.0, 0.0), None, length=N)
    t = jnp.arange(N) * TS
    du = u - 1.0 / (B_D / (1 - A_D))  # move from the steady input that holds y = 1
    trap = lambda f: jnp.sum(0.5 * (f[1:] + f[:-1]) * jnp.diff(t))  # noqa: E731
    return trap(e**2) + weight * trap(du**2)


@pytest.fixture(scope="module")
def grid_optimum():
    """Brute-force minimum over a 121 × 121 grid: the independent oracle of the tuner."""
    kp, ki = np.meshgrid(np.linspace(0.0, 6.0, 121), np.linspace(0.0, 6.0, 121), indexing="ij")
    c = np.asarray(jax.jit(jax.vmap(_cost))(jnp.stack([kp.ravel(), ki.ravel()], 1)))
    k = int(np.nanargmin(c))
    return np.array([kp.ravel()[k], ki.ravel()[k]]), float(c[k])


@pytest.mark.parametrize("gradient", [False, True])
def test_optimize_pi_finds_grid_optimum(grid_optimum, gradient):
    """Oracle: brute-force grid search of the same cost (spacing 0.05): the optimiser is at least as good
    and lies within one grid step of the grid's best point."""
    xg, cg = grid_optimum
    cost = _cost if gradient else jax.jit(_cost)
    res = optimize_pi(cost, [1.0, 1.0], bounds=[(0.0, 6.0), (0.0, 6.0)] if gradient else None,
                      gradient=gradient, options={"maxiter": 400})
    assert res["fun"] <= cg + 1e-12
    np.testing.assert_allclose(res["x"], xg, atol=0.05)


def test_ise_plus_effort_and_errors():
    """Oracle: trapezoidal integrals of constants (ISE of e = 2 over 3 s is 12; effort of du = 1 is 3)."""
    t = np.linspace(0.0, 3.0, 7)
    assert ise_plus_effort(t, np.full(7, 2.0), np.ones(7), weight=0.5) == pytest.approx(12.0 + 1.5)
    with pytest.raises(ParameterError, match="dead_time"):
        ziegler_nichols(FOPDT(1.0, 0.0, 1.0))
    with pytest.raises(ParameterError, match="kind"):
        ziegler_nichols(TRUE, "PD")
    with pytest.raises(ParameterError, match="time_constant"):
        FOPDT(1.0, 1.0, -2.0)
    with pytest.raises(ParameterError, match="method"):
        fit_fopdt(np.arange(5.0), np.arange(5.0), method="magic")
    with pytest.raises(H2loopError, match="not finite"):
        optimize_pi(lambda x: np.inf, [1.0])

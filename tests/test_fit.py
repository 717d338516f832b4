"""Fitting parameters to data (h2loop.fitting).

Oracles: a model linear in its parameters, whose least-squares estimate and 95 % intervals are known in closed
form (normal equations, Student t); forward-mode Jacobians against central finite differences of the residuals;
recovery of known drag area and rolling coefficient from noisy synthetic speed data (the truth inside the 95 %
interval); a convex problem from many starts reaching one minimum.
"""

import json
import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.stats import t as student_t

from h2loop.core.declare import Binding, Param
from h2loop.core.plant import AbstractPlant
from h2loop.core.scenario import Scenario, SolverOptions
from h2loop.core.variable import variables
from h2loop.fitting import fit_system
from h2loop.fitting.problem import make_problem
from h2loop.systems.base import System


class _Line(AbstractPlant):
    """``x(0) = a``, ``dx/dt = b``: the output is ``a + b t`` exactly under RK4 (a polynomial of degree 1)."""

    parameters = (Param("a"), Param("b"))
    params: dict
    states: tuple = eqx.field(static=True, default=variables(("position", "m")))
    inputs: tuple = eqx.field(static=True, default=())
    outputs: tuple = eqx.field(static=True, default=())

    def f(self, t, x, u, p):
        return jnp.reshape(p["b"], (1,))

    def initial_state(self, p):
        return jnp.reshape(p["a"], (1,))


def _line_system(a=0.0, b=0.0):
    plant = _Line({"a": a, "b": b})
    return System(plant, binding=Binding.of([(0, (), "line", _Line.parameters)]))


def _line_data(seed=3):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 10.0, 41)
    y = 1.5 - 0.7 * t + 0.2 * rng.standard_normal(t.size)
    return t, y


def _closed_form(t, y):
    X = np.stack([np.ones_like(t), t], axis=1)
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ beta
    dof = len(t) - 2
    cov = (r @ r / dof) * np.linalg.inv(X.T @ X)
    half = student_t.ppf(0.975, dof) * np.sqrt(np.diag(cov))
    return beta, np.stack([beta - half, beta + half], axis=1), cov, r @ r


@pytest.mark.parametrize("starts", [1, 4])
def test_linear_model_matches_closed_form_least_squares(starts):
    t, y = _line_data()
    scen = Scenario(10.0, {}, {}, SolverOptions("rk4", 0.25), 0.25)
    free = {"line.a": (0.0, -math.inf, math.inf), "line.b": (0.5, -10.0, 10.0)}
    res = fit_system(_line_system(), scen, {"time [s]": t, "position [m]": y}, free, {"position [m]": 1.0},
                     starts=starts, seed=2)
    beta, ci, cov, ssr = _closed_form(t, y)
    assert res.status == "converged"
    np.testing.assert_allclose(res.values, beta, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(res.ci95, ci, rtol=1e-6)
    np.testing.assert_allclose(res.cost, ssr, rtol=1e-9)
    corr = cov[0, 1] / math.sqrt(cov[0, 0] * cov[1, 1])
    np.testing.assert_allclose(res.correlation[0, 1], corr, rtol=1e-6)
    assert len(res.solution.costs) == starts
    np.testing.assert_allclose(res.solution.costs, ssr, rtol=1e-7)  # convex: every start reaches the minimum
    assert not res.warnings


def test_scalar_targets_join_the_closed_form(tmp_path):
    """Targets on the final value (``a + 10 b``) and the mean of the logged samples (``a + 5 b``, 41 samples
    on [0, 10]) are two more weighted rows of the same linear least-squares problem."""
    t, y = _line_data()
    scen = Scenario(10.0, {}, {}, SolverOptions("rk4", 0.25), 0.25)
    free = {"line.a": (0.0, -math.inf, math.inf), "line.b": (0.5, -10.0, 10.0)}
    targets = {"end": ("position [m]", "final", -5.0, 3.0), "mean": ("position [m]", "mean", -2.0, 2.0)}
    res = fit_system(_line_system(), scen, {"time [s]": t, "position [m]": y}, free, {"position [m]": 1.0},
                     targets=targets)
    X = np.vstack([np.stack([np.ones_like(t), t], axis=1), [[3.0, 30.0], [2.0, 10.0]]])
    Y = np.concatenate([y, [-15.0, -4.0]])
    beta, *_ = np.linalg.lstsq(X, Y, rcond=None)
    r = Y - X @ beta
    cov = (r @ r / (len(Y) - 2)) * np.linalg.inv(X.T @ X)
    half = student_t.ppf(0.975, len(Y) - 2) * np.sqrt(np.diag(cov))
    np.testing.assert_allclose(res.values, beta, rtol=1e-7)
    np.testing.assert_allclose(res.ci95, np.stack([beta - half, beta + half], axis=1), rtol=1e-6)
    from h2loop.fitting.figure import fit_figure

    assert fit_figure(res, tmp_path / "fit.png").stat().st_size > 10_000  # data panel and targets panel


def test_targets_only():
    """No data: final ``10 b`` and mean ``5 b`` (``a = 0``) aim at 4 and 3; least squares gives
    ``b = (10*4 + 5*3) / (10^2 + 5^2) = 0.44``."""
    scen = Scenario(10.0, {}, {}, SolverOptions("rk4", 0.25), 0.25)
    targets = {"end": ("position [m]", "final", 4.0, 1.0), "mean": ("position [m]", "mean", 3.0, 1.0)}
    res = fit_system(_line_system(), scen, None, {"line.b": (0.1, 0.0, 5.0)}, {}, targets=targets)
    np.testing.assert_allclose(res["line.b"], 0.44, rtol=1e-8)
    assert res.targets["end"]["fitted"] == pytest.approx(4.4, rel=1e-8)  # 10 b
    assert res.targets["mean"]["fitted"] == pytest.approx(2.2, rel=1e-8)  # 5 b
    assert res.as_dict()["targets"]["end"]["target"] == 4.0


def test_unidentifiable_pair_is_warned():
    """Oracle: ``a`` and ``c`` enter only as their sum ``a + c``, so the Jacobian has rank 1 in them."""

    class _Sum(_Line):
        parameters = (Param("a"), Param("b"), Param("c"))

        def initial_state(self, p):
            return jnp.reshape(p["a"] + p["c"], (1,))

    plant = _Sum({"a": 0.0, "b": 0.0, "c": 0.0})
    system = System(plant, binding=Binding.of([(0, (), "line", _Sum.parameters)]))
    t, y = _line_data()
    scen = Scenario(10.0, {}, {}, SolverOptions("rk4", 0.25), 0.25)
    free = {"line.a": (0.1, -5.0, 5.0), "line.b": (0.5, -10.0, 10.0), "line.c": (0.2, -5.0, 5.0)}
    res = fit_system(system, scen, {"time [s]": t, "position [m]": y}, free, {"position [m]": 1.0})
    assert any("not identifiable" in w and "line.a" in w and "line.c" in w for w in res.warnings)
    assert np.all(np.isinf(res.ci95[[0, 2]]))
    np.testing.assert_allclose(res["line.a"] + res["line.c"], _closed_form(t, y)[0][0], rtol=1e-6)


def test_fit_where_the_simulation_fails_raises():
    """``dx/dt = log(b)`` is NaN for every ``b < 0``: no step out of the bounds (-10, -0.1) helps."""
    from h2loop.core.errors import SimulationError

    class _Log(_Line):
        def f(self, t, x, u, p):
            return jnp.reshape(jnp.log(p["b"]), (1,))

    system = System(_Log({"a": 0.0, "b": 1.0}), binding=Binding.of([(0, (), "line", _Log.parameters)]))
    t, y = _line_data()
    scen = Scenario(10.0, {}, {}, SolverOptions("rk4", 0.25), 0.25)
    with pytest.raises(SimulationError, match="not finite.*line.b"):
        fit_system(system, scen, {"time [s]": t, "position [m]": y}, {"line.b": (-1.0, -10.0, -0.1)},
                   {"position [m]": 1.0}, max_steps=5)


def _bicycle(duration, overrides=None):
    from h2loop.io.scenario_file import load_scenario
    from h2loop.run import prepare

    spec = load_scenario("scenarios/hung2020_flat.toml", {"simulation.duration": duration} | (overrides or {}))
    return prepare(spec)


TRUTH = {"plant.bike.drag_area": 0.45, "plant.bike.rolling_coefficient": 0.0075}


def _ride(duration, noise, seed=1, every=50):
    from h2loop.sim import simulate

    system, scen = _bicycle(duration)
    pp, cps = system.values_for(TRUTH)
    tr = simulate(system.plant, system.controllers, scen, plant_params=pp, controller_params=cps)
    t, v = tr.t[::every], tr["speed [m/s]"][::every]
    return system, scen, {"time [s]": t, "speed [m/s]": v + noise * np.random.default_rng(seed).standard_normal(t.size)}


def test_jacobian_matches_central_differences():
    system, scen, data = _ride(8.0, 0.0)
    free = {"plant.bike.drag_area": (0.5, 0.0, 5.0), "plant.bike.rolling_coefficient": (0.006, 0.0, 0.1),
            "plant.rider.pedal_force": (90.0, 0.0, 1000.0)}
    prob = make_problem(system, scen, free, {"speed [m/s]": 1.0}, data)
    theta = np.array([0.5, 0.006, 90.0])
    J = np.asarray(jax.jit(jax.jacfwd(prob.residuals))(jnp.asarray(theta)))
    res = jax.jit(prob.residuals)
    fd = np.empty_like(J)
    for i in range(3):
        h = 1e-4 * theta[i]
        e = np.zeros(3)
        e[i] = h
        fd[:, i] = (np.asarray(res(jnp.asarray(theta + e))) - np.asarray(res(jnp.asarray(theta - e)))) / (2 * h)
    scale = np.max(np.abs(fd), axis=0)
    assert np.all(scale > 0)
    np.testing.assert_allclose(J / scale, fd / scale, atol=1e-6)


def test_recovers_drag_and_rolling_from_noisy_speed(tmp_path):
    """Synthetic ride with known parameters and 0.02 m/s noise: the truth lies inside the 95 % intervals."""
    import pandas as pd

    import h2loop

    system, scen, data = _ride(30.0, 0.02)
    pd.DataFrame(data).to_csv(tmp_path / "ride.csv", index=False)
    (tmp_path / "flat.toml").write_text(open("scenarios/hung2020_flat.toml").read())
    (tmp_path / "ride.toml").write_text(
        'scenario = "flat.toml"\ndata = "ride.csv"\n[set]\n"simulation.duration" = 30.0\n'
        '[free."plant.bike.drag_area"]\nstart = 0.7\n[free."plant.bike.rolling_coefficient"]\nstart = 0.003\n'
        '[match."speed [m/s]"]\n')
    res = h2loop.fit(tmp_path / "ride.toml", out=tmp_path / "out")
    assert res.status == "converged"
    for key, truth in TRUTH.items():
        lo, hi = res.ci95[res.keys.index(key)]
        assert lo < truth < hi, (key, truth, lo, hi)
        assert hi - lo < 0.1 * truth  # the data determine both well
    doc = json.loads((tmp_path / "out" / "fit.json").read_text())
    assert set(doc) >= {"parameters", "cost", "iterations", "status", "correlation"}
    assert set(doc["parameters"]["plant.bike.drag_area"]) == {"value", "ci95", "start"}
    assert doc["parameters"]["plant.bike.drag_area"]["start"] == 0.7
    assert (tmp_path / "out" / "fit.png").stat().st_size > 10_000
    # the fitted set loads in a scenario, with tag C on the fitted entries
    from h2loop.io.scenario_file import load_scenario

    (tmp_path / "out" / "flat.toml").write_text(
        open("scenarios/hung2020_flat.toml").read().replace('params = "hung2020"', 'params = "parameters.toml"'))
    spec = load_scenario(tmp_path / "out" / "flat.toml")
    p = spec.params.parameter("plant.bike.drag_area")
    assert p.tag == "C" and p.value == res["plant.bike.drag_area"]

"""Scalar targets on summary metrics (windows, gains) and fits over several scenarios (h2loop.fitting).

Oracles: the closed form of a line ``x = a + b t`` logged every 0.25 s (window means, maxima, gains); the
closed-form least squares of targets linear in the parameters; recovery of known parameters from targets that
the model itself produced at those parameters (several scenarios, two batches); cases run in one vmapped batch
against the same cases built one by one from their scenario files; derivatives of the statistics against
central finite differences.
"""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop.core.declare import Binding, Param
from h2loop.core.plant import AbstractPlant
from h2loop.core.scenario import Scenario, SolverOptions
from h2loop.core.variable import variables
from h2loop.fitting import fit_cases
from h2loop.fitting.cases import Case
from h2loop.fitting.problem import make_cases_problem, make_problem
from h2loop.fitting.targets import Stat, Target
from h2loop.io.scenario_file import load_scenario
from h2loop.run import prepare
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


def _line_system():
    return System(_Line({"a": 0.0, "b": 0.0}), binding=Binding.of([(0, (), "line", _Line.parameters)]))


LINE = Scenario(10.0, {}, {}, SolverOptions("rk4", 0.25), 0.25)
FREE = {"line.a": (0.0, -math.inf, math.inf), "line.b": (0.5, -10.0, 10.0)}


def test_window_and_gain_statistics_of_a_line():
    """Samples ``t = 0, 0.25, ..., 10``; the window [2, 4) holds t = 2 ... 3.75 (mean 2.875)."""
    x = "position [m]"
    targets = {"mean": Target(Stat(x, "mean", (2.0, 4.0)), 0.0), "max": Target(Stat(x, "max", (2.0, 4.0)), 0.0),
               "min": Target(Stat(x, "min", (2.0, 4.0)), 0.0), "final": Target(Stat(x), 0.0),
               "gain": Target(Stat(x), 0.0, relative_to=Stat(x, "mean", (2.0, 4.0)))}
    prob = make_problem(_line_system(), LINE, FREE, {}, None, targets)
    a, b = 1.5, 0.7
    got = np.asarray(jax.jit(prob.statistics)(jnp.asarray([a, b])))
    mean = a + 2.875 * b
    np.testing.assert_allclose(got, [mean, a + 3.75 * b, a + 2.0 * b, a + 10 * b, 100 * ((a + 10 * b) / mean - 1)],
                               rtol=1e-13)


def test_window_targets_join_the_closed_form():
    """Window means and maxima are linear in (a, b) here: the fit is the weighted linear least squares."""
    x = "position [m]"
    rows = [("m1", Stat(x, "mean", (0.0, 2.0)), [1, 0.875], 1.0, 2.0), ("m2", Stat(x, "max", (5.0, 7.5)), [1, 7.25],
            3.0, 0.5), ("m3", Stat(x, "min", (8.0, 9.0)), [1, 8.0], 4.0, 1.0)]
    targets = {n: Target(s, v, w) for n, s, _, v, w in rows}
    res = make_problem(_line_system(), LINE, FREE, {}, None, targets)
    from h2loop.fitting.api import _solve

    fit = _solve(res)
    X = np.array([r[2] for r in rows]) * np.array([r[4] for r in rows])[:, None]
    Y = np.array([r[3] * r[4] for r in rows])
    beta, *_ = np.linalg.lstsq(X, Y, rcond=None)
    assert fit.status == "converged"
    np.testing.assert_allclose(fit.values, beta, rtol=1e-7)
    assert fit.targets["m2"]["window"] == [5.0, 7.5] and fit.targets["m2"]["statistic"] == "max"


def _first_order(overrides=None):
    return prepare(load_scenario("scenarios/first_order_pi.toml", overrides or {}))


TRUTH = np.array([5.0, 0.5])  # plant.time_constant, controller.ki
KEYS = ("plant.time_constant", "controller.ki")
Y = "output [-]"


def _targets():
    return {"peak, K = 2": Stat(Y, "max", (1.0, 15.0), "K = 2"), "early, K = 4": Stat(Y, "mean", (1.0, 4.0), "K = 4"),
            "control, K = 4": Stat("control input [-]", "max", None, "K = 4"),
            "load dip, short": Stat(Y, "min", (20.0, 30.0), "short"),
            "gain K = 4 vs 2": (Stat(Y, "mean", (1.0, 6.0), "K = 4"), Stat(Y, "mean", (1.0, 6.0), "K = 2"))}


def _cases():
    system, scen = _first_order()
    short = _first_order({"simulation.duration": 30.0})
    return {"K = 2": Case(system, scen, {"plant.gain": 2.0}), "K = 4": Case(system, scen, {"plant.gain": 4.0}),
            "short": Case(*short)}


def _problem(values=None):
    free = {k: (v, 0.05, 50.0) for k, v in zip(KEYS, TRUTH if values is None else values, strict=True)}
    tg = {}
    for name, s in _targets().items():
        stat, ref = s if isinstance(s, tuple) else (s, None)
        tg[name] = Target(stat, 0.0, 1.0, ref)
    return make_cases_problem(_cases(), free, targets=tg)


def test_several_scenarios_recover_known_parameters_from_their_own_metrics():
    """Targets made by the model at the truth (two batches: two gains vmapped, a shorter run alone); from a
    start far off, the fit returns the truth."""
    truth_stats = np.asarray(jax.jit(_problem().statistics)(jnp.asarray(TRUTH)))
    targets = {}
    for (name, s), v in zip(_targets().items(), truth_stats, strict=True):
        stat, ref = s if isinstance(s, tuple) else (s, None)
        targets[name] = Target(stat, float(v), 1.0 / abs(v), ref)
    free = {"plant.time_constant": (2.5, 0.05, 50.0), "controller.ki": (1.2, 0.05, 50.0)}
    res = fit_cases(_cases(), free, targets, rtol=1e-10, atol=1e-12)
    assert len(res.problem.groups) == 2
    assert res.status == "converged"
    np.testing.assert_allclose(res.values, TRUTH, rtol=1e-6)
    for name in targets:
        assert res.targets[name]["fitted"] == pytest.approx(res.targets[name]["target"], rel=1e-7)
    assert res.targets["gain K = 4 vs 2"]["relative to"]["scenario"] == "K = 2"


def test_batched_cases_equal_cases_built_one_by_one():
    """The vmapped batch of two gains gives the statistics of the two scenarios built from their files."""
    batched = np.asarray(jax.jit(_problem().statistics)(jnp.asarray(TRUTH)))
    one = {"K = 2": Case(*_first_order({"plant.gain": 2.0})), "K = 4": Case(*_first_order({"plant.gain": 4.0})),
           "short": Case(*_first_order({"simulation.duration": 30.0}))}
    free = {k: (v, 0.05, 50.0) for k, v in zip(KEYS, TRUTH, strict=True)}
    tg = {n: Target(*(s if isinstance(s, tuple) else (s, None))[:1], 0.0, 1.0,
                    s[1] if isinstance(s, tuple) else None) for n, s in _targets().items()}
    prob = make_cases_problem(one, free, targets=tg)
    assert len(prob.groups) == 3
    np.testing.assert_allclose(batched, np.asarray(jax.jit(prob.statistics)(jnp.asarray(TRUTH))), rtol=1e-12)


def test_statistic_derivatives_match_central_differences():
    """Forward-mode Jacobian of window means, maxima, minima and gains against central differences."""
    prob = _problem()
    theta = jnp.asarray(TRUTH)
    J = np.asarray(jax.jit(jax.jacfwd(prob.statistics))(theta))
    f = jax.jit(prob.statistics)
    fd = np.empty_like(J)
    for i in range(2):
        e = np.zeros(2)
        e[i] = 1e-5 * TRUTH[i]
        fd[:, i] = (np.asarray(f(theta + e)) - np.asarray(f(theta - e))) / (2 * e[i])
    scale = np.maximum(np.max(np.abs(fd), axis=1, keepdims=True), 1e-12)
    np.testing.assert_allclose(J / scale, fd / scale, atol=1e-5)


def test_unlogged_outputs_are_targets():
    """The bicycle logs only its stack voltage of the outputs; stack power and propulsion force are evaluated
    from the logged samples inside the fit, equal to the study's numpy evaluation (``h2loop.simulate`` +
    ``with_outputs``)."""
    from h2loop.sim import simulate

    system, scen = prepare(load_scenario("scenarios/hung2020_flat.toml", {"simulation.duration": 6.0}))
    targets = {"P": Target(Stat("stack power [W]", "mean", (4.0, 6.0)), 1.0),
               "F": Target(Stat("propulsion force [N]", "max"), 1.0)}
    prob = make_problem(system, scen, {"plant.bike.drag_area": (0.5, 0.1, 2.0)}, {}, None, targets)
    got = np.asarray(jax.jit(prob.statistics)(jnp.asarray([0.5])))
    tr = system.postprocess(simulate(system.plant, system.controllers, scen))
    t = tr.t
    w = (t >= 4.0 - 1e-9) & (t < 6.0 - 1e-9)
    np.testing.assert_allclose(got, [np.mean(tr["stack power [W]"][w]), np.max(tr["propulsion force [N]"])],
                               rtol=1e-9)

"""Running reductions inside the loop (h2loop.sim.batch_reduce).

Oracle: numpy's max, min and trapezoid rule over the rows that batch() logs for the same designs (an
independent path: the logged table, reduced after the run).
"""

import numpy as np
import pytest

from h2loop.controllers import PID
from h2loop.core import ParameterError, Scenario, SolverOptions, Step, UnknownNameError
from h2loop.models import LinearPlant
from h2loop.sim import batch, batch_reduce, stack

A = np.array([[0.0, 1.0], [-2.0, -0.5]])
B = np.array([[0.0], [1.0]])


def _setup():
    plant = LinearPlant(A, B, states=["p", "v"], inputs=["u"])
    pid = PID("p", "r", "u", 0.02, kp=1.0, ki=0.5)
    sc = Scenario(3.0, {"r": Step(0.5, 0.0, 1.0)}, solver=SolverOptions("rk4", step=0.005))
    designs = stack([dict(pid.params, kp=np.asarray(k)) for k in (0.5, 1.0, 2.0)])
    return plant, pid, sc, designs


def test_reductions_equal_numpy_over_the_logged_rows():
    """Oracle: np.max/np.min/np.trapezoid/last row of batch()'s rows, per design, to 1e-12."""
    plant, pid, sc, designs = _setup()
    tr = batch(plant, pid, sc, controller_params=designs)
    red = batch_reduce(plant, pid, sc, {"p [-]": ("max", "min", "final"), "u [-]": ("integral", "mean")},
                       controller_params=designs)
    t = tr.t
    np.testing.assert_allclose(red["p [-]", "max"], tr["p [-]"].max(axis=1), rtol=1e-12)
    np.testing.assert_allclose(red["p [-]", "min"], tr["p [-]"].min(axis=1), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(red["p [-]", "final"], tr["p [-]"][:, -1], rtol=1e-12)
    integral = np.trapezoid(tr["u [-]"], t, axis=1)
    np.testing.assert_allclose(red["u [-]", "integral"], integral, rtol=1e-12)
    np.testing.assert_allclose(red["u [-]", "mean"], integral / 3.0, rtol=1e-12)
    assert red.status.tolist() == [0, 0, 0]


def test_bad_reduction_requests_name_the_problem():
    """Oracle: boundary validation names the column or the reduction, with close matches."""
    plant, pid, sc, designs = _setup()
    with pytest.raises(UnknownNameError, match=r"'pp'; known: p \[-\]"):
        batch_reduce(plant, pid, sc, {"pp": "max"}, controller_params=designs)
    with pytest.raises(ParameterError, match="did you mean 'max'"):
        batch_reduce(plant, pid, sc, {"p [-]": "maxx"}, controller_params=designs)


def _window(t, a, b):
    eps = 1e-9 * max(1.0, abs(b))
    return (t >= a - eps) & (t < b - eps)


def test_windowed_and_sample_mean_reductions_equal_numpy_over_the_logged_rows():
    """Oracle: np.max/np.min/np.mean over the logged samples inside each window [a, b) (and over all samples for
    the sample mean), per design, to 1e-12; the whole-run reductions unchanged beside them."""
    plant, pid, sc, designs = _setup()
    tr = batch(plant, pid, sc, controller_params=designs)
    spec = {"p [-]": ("max", ("max", 0.5, 1.5), ("min", 1.0, 3.0), ("sample_mean", 2.0, 3.0), "sample_mean"),
            "u [-]": [("sample_mean", 0.0, 0.51)]}
    red = batch_reduce(plant, pid, sc, spec, controller_params=designs)
    t, p, u = tr.t[0], tr["p [-]"], tr["u [-]"]
    np.testing.assert_allclose(red["p [-]", "max"], p.max(axis=1), rtol=1e-12)
    np.testing.assert_allclose(red["p [-]", "max", 0.5, 1.5], p[:, _window(t, 0.5, 1.5)].max(axis=1), rtol=1e-12)
    np.testing.assert_allclose(red["p [-]", "min", 1.0, 3.0], p[:, _window(t, 1.0, 3.0)].min(axis=1), rtol=1e-12)
    np.testing.assert_allclose(red["p [-]", "sample_mean", 2.0, 3.0], p[:, _window(t, 2.0, 3.0)].mean(axis=1),
                               rtol=1e-12)
    np.testing.assert_allclose(red["p [-]", "sample_mean"], p.mean(axis=1), rtol=1e-12)
    assert _window(t, 0.0, 0.51).sum() == 26  # t = 0, 0.02, ..., 0.50
    np.testing.assert_allclose(red["u [-]", "sample_mean", 0.0, 0.51], u[:, _window(t, 0.0, 0.51)].mean(axis=1),
                               rtol=1e-12, atol=1e-15)


def test_bad_windows_name_the_problem():
    """Oracle: boundary validation of windows (shape, order, a window with no sample of the run)."""
    plant, pid, sc, designs = _setup()
    for bad in [("max", 2.0, 1.0), ("integral", 0.0, 1.0), ("max", 0.0, float("nan")), ("max", True, 1.0)]:
        with pytest.raises(ParameterError, match=r"\(op, a, b\)"):
            batch_reduce(plant, pid, sc, {"p [-]": [bad]}, controller_params=designs)
    with pytest.raises(ParameterError, match="one of max, min"):
        batch_reduce(plant, pid, sc, {"p [-]": ("max", "0", 1.0)}, controller_params=designs)
    with pytest.raises(ParameterError, match="at least one sample"):
        batch_reduce(plant, pid, sc, {"p [-]": [("max", 3.5, 4.0)]}, controller_params=designs)

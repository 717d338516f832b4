"""Tests of h2loop.analysis.linearize: Jacobians, steady-state gain, frequency response, StateSpace export."""

import sys

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop.analysis import (
    LinearSystem,
    find_operating_point,
    finite_difference_gains,
    frequency_response,
    linearize,
    steady_state_gain,
)
from h2loop.core import AbstractPlant, H2loopError, ParameterError, UnknownNameError, variables
from h2loop.models.lti import LinearPlant


class Pendulum(AbstractPlant):
    """Damped pendulum with torque input: ``θ'' = −(g/l) sin θ − c θ' + u/(m l²)``; output ``l sin θ``."""

    params: dict = eqx.field(default_factory=lambda: dict(g=9.81, l=0.7, c=0.4, m=1.3))
    states: tuple = eqx.field(static=True, default=variables(("angle", "rad"), ("rate", "rad/s")))
    inputs: tuple = eqx.field(static=True, default=variables(("torque", "N m")))
    outputs: tuple = eqx.field(static=True, default=variables(("offset", "m"), ("height", "m")))

    def f(self, t, x, u, p):
        th, w = x
        return jnp.stack([w, -p["g"] / p["l"] * jnp.sin(th) - p["c"] * w + u[0] / (p["m"] * p["l"] ** 2)])

    def g(self, t, x, u, p):
        return jnp.stack([p["l"] * jnp.sin(x[0]), -p["l"] * jnp.cos(x[0])])


def _np_f(x, u, p):
    th, w = x
    return np.array([w, -p["g"] / p["l"] * np.sin(th) - p["c"] * w + u[0] / (p["m"] * p["l"] ** 2)])


def _np_g(x, u, p):
    return np.array([p["l"] * np.sin(x[0]), -p["l"] * np.cos(x[0])])


@pytest.fixture(scope="module")
def pendulum_point():
    plant = Pendulum()
    op = find_operating_point(plant, [2.0], [0.3, 0.0])
    return plant, op, linearize(plant, op)


def test_against_central_finite_differences(pendulum_point):
    """Oracle: central finite differences (h = 1e-6) of an independent numpy right-hand side."""
    plant, op, lin = pendulum_point
    p, x0, u0, h = plant.params, op.x, op.u, 1e-6
    A = np.stack([(_np_f(x0 + h * e, u0, p) - _np_f(x0 - h * e, u0, p)) / (2 * h) for e in np.eye(2)], 1)
    B = ((_np_f(x0, u0 + h, p) - _np_f(x0, u0 - h, p)) / (2 * h))[:, None]
    C = np.stack([(_np_g(x0 + h * e, u0, p) - _np_g(x0 - h * e, u0, p)) / (2 * h) for e in np.eye(2)], 1)
    np.testing.assert_allclose(lin.A, A, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(lin.B, B, rtol=1e-8)
    np.testing.assert_allclose(lin.C, C, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(lin.D, 0.0)
    np.testing.assert_allclose(lin.y0, _np_g(x0, u0, p))


def test_against_python_control_linearize(pendulum_point):
    """Oracle: python-control's nlsys + linearize (its own finite differences) on the same dynamics."""
    control = pytest.importorskip("control")
    plant, op, lin = pendulum_point
    p = plant.params
    nl = control.nlsys(lambda t, x, u, params: _np_f(x, u, p), lambda t, x, u, params: _np_g(x, u, p),
                       states=2, inputs=1, outputs=2)
    ref = control.linearize(nl, op.x, op.u)
    for a, b in ((lin.A, ref.A), (lin.B, ref.B), (lin.C, ref.C), (lin.D, ref.D)):
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
    ss = lin.to_statespace()
    assert ss.input_labels == ["torque"] and ss.output_labels == ["offset", "height"]
    np.testing.assert_allclose(control.dcgain(ss), steady_state_gain(lin), rtol=1e-10)


def test_steady_state_gain_matches_operating_point_shift(pendulum_point):
    """Oracle: G(0) = d y_ss/d u, the central difference of two solved equilibria (error O(h²))."""
    plant, op, lin = pendulum_point

    def y_ss(u):
        return find_operating_point(plant, u, op.x).y

    fd = finite_difference_gains(y_ss, op.u, h=1e-4, relative=False, y0=op.y)
    np.testing.assert_allclose(lin.steady_state_gain(), fd, rtol=1e-6, atol=1e-9)


def test_frequency_response_and_dcgain_random_system():
    """Oracle: python-control frequency_response and dcgain of a random stable state-space model."""
    control = pytest.importorskip("control")
    rng = np.random.default_rng(3)
    n, m, p = 5, 3, 2
    A = rng.normal(size=(n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)  # shift to stability
    B, C, D = rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m))
    lin = linearize(LinearPlant(A, B, C, D), np.zeros(n), np.zeros(m))
    np.testing.assert_allclose(lin.A, A)
    np.testing.assert_allclose(lin.D, D)
    ref = control.ss(A, B, C, D)
    w = np.logspace(-2, 2, 25)
    Gw = frequency_response(lin, w)
    assert Gw.shape == (25, p, m)
    np.testing.assert_allclose(Gw, np.moveaxis(control.frequency_response(ref, w).complex, -1, 0),
                               rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(steady_state_gain((A, B, C, D)), control.dcgain(ref), rtol=1e-10)
    np.testing.assert_allclose(np.sort_complex(lin.poles), np.sort_complex(ref.poles()), rtol=1e-10)


def test_output_selection_and_errors():
    """Oracle: selecting a state as output gives C = its unit row; a pure integrator has no DC gain."""
    plant = Pendulum()
    lin = linearize(plant, [0.0, 0.0], [0.0], outputs=["rate", "offset [m]"])
    assert [v.name for v in lin.outputs] == ["rate", "offset"]
    np.testing.assert_allclose(lin.C, [[0.0, 1.0], [0.7, 0.0]], atol=1e-15)
    with pytest.raises(UnknownNameError, match="angel"):
        linearize(plant, [0.0, 0.0], [0.0], outputs=["angel"])
    with pytest.raises(ParameterError, match="u0"):
        linearize(plant, [0.0, 0.0])
    z, one = np.zeros((1, 1)), np.ones((1, 1))
    integrator = LinearSystem(A=z, B=one, C=one, D=z, states=(), inputs=(), outputs=(),
                              x0=np.zeros(1), u0=np.zeros(1), y0=np.zeros(1))
    with pytest.raises(ParameterError, match="integrator"):
        steady_state_gain(integrator)


def test_to_statespace_without_python_control(monkeypatch, pendulum_point):
    """Oracle: the documented behaviour — a clear error naming the package when it is not installed."""
    monkeypatch.setitem(sys.modules, "control", None)  # makes `import control` raise ImportError
    with pytest.raises(H2loopError, match="pip install control"):
        pendulum_point[2].to_statespace()


def test_docs_example_runs(capsys):
    """Oracle: the example of docs/analysis.md runs as written; its printed RGA is the analytic one of the
    tanks' steady map h1 = (u1 + 0.3 u2)², h2 = (u1 + 0.8 u2)²: at u = (1, 1), G = [[2.6, 0.78], [3.6, 2.88]],
    λ11 = 1/(1 − 0.78·3.6/(2.6·2.88)) = 1.6."""
    import pathlib
    import re

    text = (pathlib.Path(__file__).parents[1] / "docs" / "analysis.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 1
    exec(compile(blocks[0], "docs/analysis.md", "exec"), {"__name__": "docs_example"})
    out = capsys.readouterr().out
    assert "[[ 1.6 -0.6]" in out and "('h1<-u1', 'h2<-u2')" in out

"""LQR design and the LQR tracking controller.

Oracles: python-control's ``lqr``/``dlqr`` on random systems; the scalar analytic Riccati solutions
(continuous ``S = R(a + sqrt(a² + b²Q/R))/b²``, ``S = sqrt(QR)`` for a = 0, b = 1); Kalman's inverse-LQR
condition; the published gain K = [1.97 0.14] of seed 001 (Maghfiroh et al. 2020, section 3).
"""

import numpy as np
import pytest

from h2loop.controllers.lqr import LQRTracking, dlqr, inverse_lqr_siso, lqr, tracking_gain
from h2loop.core import Constant, Scenario
from h2loop.core.errors import ParameterError
from h2loop.models import LinearPlant

control = pytest.importorskip("control")


def _random_system(rng, n, m):
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    H = rng.normal(size=(n, n))
    Q = H @ H.T + 0.1 * np.eye(n)
    G = rng.normal(size=(m, m))
    R = G @ G.T + 0.5 * np.eye(m)
    return A, B, Q, R


@pytest.mark.parametrize("seed", range(6))
def test_lqr_matches_python_control(seed):
    """Oracle: python-control lqr on random stabilisable systems (K, S, E to 1e-8)."""
    rng = np.random.default_rng(seed)
    A, B, Q, R = _random_system(rng, 2 + seed % 3, 1 + seed % 2)
    K, S, E = lqr(A, B, Q, R)
    Kc, Sc, Ec = control.lqr(A, B, Q, R)
    np.testing.assert_allclose(K, Kc, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(S, Sc, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(E), np.sort_complex(Ec), rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("seed", range(6))
def test_dlqr_matches_python_control(seed):
    """Oracle: python-control dlqr on random systems (K, S, E to 1e-8)."""
    rng = np.random.default_rng(100 + seed)
    A, B, Q, R = _random_system(rng, 2 + seed % 3, 1 + seed % 2)
    K, S, E = dlqr(A, B, Q, R)
    Kc, Sc, Ec = control.dlqr(A, B, Q, R)
    np.testing.assert_allclose(K, Kc, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(S, Sc, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(E), np.sort_complex(Ec), rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("a,b,q,r", [(0.0, 1.0, 4.0, 1.0), (0.0, 1.0, 2.0, 3.0), (-1.5, 2.0, 1.0, 0.5),
                                     (0.7, 0.3, 5.0, 2.0)])
def test_scalar_lqr_analytic(a, b, q, r):
    """Oracle: scalar CARE 2aS - b²S²/r + q = 0, S = r(a + sqrt(a² + b²q/r))/b² (S = sqrt(qr) for a=0,
    b=1)."""
    K, S, E = lqr([[a]], [[b]], [[q]], [[r]])
    S_exact = r * (a + np.sqrt(a * a + b * b * q / r)) / (b * b)
    assert S[0, 0] == pytest.approx(S_exact, rel=1e-12)
    assert K[0, 0] == pytest.approx(b * S_exact / r, rel=1e-12)
    assert E[0].real == pytest.approx(-np.sqrt(a * a + b * b * q / r), rel=1e-12)


def test_scalar_dlqr_analytic():
    """Oracle: scalar DARE S = a²S - a²b²S²/(b²S + r) + q solved by the quadratic formula."""
    a, b, q, r = 0.9, 0.5, 2.0, 1.0
    # b²S² + (r - a²r - q b²) S - q r = 0
    c1, c0 = r - a * a * r - q * b * b, -q * r
    S_exact = (-c1 + np.sqrt(c1 * c1 - 4 * b * b * c0)) / (2 * b * b)
    K, S, _ = dlqr([[a]], [[b]], [[q]], [[r]])
    assert S[0, 0] == pytest.approx(S_exact, rel=1e-12)
    assert K[0, 0] == pytest.approx(a * b * S_exact / (b * b * S_exact + r), rel=1e-12)


def test_published_gain_is_continuous_lqr_of_eq1():
    """Oracle: seed 001 section 3, K_LQR = [1.97 0.14]. Kalman's identity |1+L(jω)|² = 1 + xᵀQx/|den|²
    gives Q = diag(1.07² - 2·0.1 - 0.9² - 2·0.04, 0.1² - 0.04²) = diag(0.0549, 0.0084), R = 1 for the
    continuous reading of eq. (1)."""
    A = [[0.9, 0.04], [1.0, 0.0]]
    B = [[1.0], [0.0]]
    K, _, E = lqr(A, B, np.diag([0.0549, 0.0084]), [[1.0]])
    np.testing.assert_allclose(K, [[1.97, 0.14]], atol=1e-12)
    test = inverse_lqr_siso(A, B, [1.97, 0.14])
    assert test["optimal"] and test["min_return_difference"] >= 1.0
    # read as discrete time (the interpretation that fits the data), the same K leaves a pole at -0.9665
    Ed = np.linalg.eigvals(np.array(A) - np.array(B) @ np.array([[1.97, 0.14]]))
    assert np.min(Ed.real) == pytest.approx(-0.9665379, abs=1e-6)


def test_bad_weights_raise():
    """Oracle: the definition of the LQR problem (Q PSD, R PD); errors name the parameter."""
    with pytest.raises(ParameterError, match="R"):
        lqr([[1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ParameterError, match="Q"):
        dlqr([[1.0]], [[1.0]], [[-1.0]], [[1.0]])


def test_tracking_controller_feedforward_reaches_reference():
    """Oracle: the closed-loop DC gain C(I - A + BK)⁻¹B N_r = 1 of a discrete design (exact ZOH of a
    continuous plant; the steady state is reached to 1e-9)."""
    import scipy.linalg

    Ac, Bc = np.array([[-1.0]]), np.array([[2.0]])
    Ts = 0.1
    Ad = scipy.linalg.expm(Ac * Ts)
    Bd = np.linalg.solve(Ac, (Ad - np.eye(1)) @ Bc)
    K, _, _ = dlqr(Ad, Bd, [[1.0]], [[0.1]])
    nr = tracking_gain(Ad, Bd, [[1.0]], K)
    plant = LinearPlant(Ac, Bc, states=["y"], inputs=["u"])
    ctrl = LQRTracking(K, ["y"], "y", "r", "u", Ts, nr=nr)
    from h2loop.sim import simulate

    traj = simulate(plant, ctrl, Scenario(20.0, {"r": Constant(3.0)}))
    assert traj["y"][-1] == pytest.approx(3.0, abs=1e-9)


def test_tracking_controller_integral_rejects_offset():
    """Oracle: integral action gives zero steady error under a model error (plant gain 30 % off)."""
    from h2loop.sim import simulate

    plant = LinearPlant([[-1.0]], [[2.6]], states=["y"], inputs=["u"])
    ctrl = LQRTracking([0.5, 0.0], ["y", "y@prev"], "y", "r", "u", 0.1, nr=0.75, ki=0.8)
    traj = simulate(plant, ctrl, Scenario(60.0, {"r": Constant(1.0)}))
    assert traj["y"][-1] == pytest.approx(1.0, abs=1e-6)

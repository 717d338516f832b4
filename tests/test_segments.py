"""A single run in compiled segments (``simulate(..., segment=K)``, h2loop.sim.segments).

Oracles: the unsegmented run of the same loop (bit for bit with fixed-step RK4, within rounding with an adaptive
stiff solver whose state is carried across segments), the sampled PI loop's analytic recurrence, and the count
of compiled segment programs (one for every duration).
"""

import numpy as np
import pytest

import h2loop
from h2loop.controllers import PID
from h2loop.core import H2loopError, Scenario, SolverOptions, Step
from h2loop.models import LinearPlant
from h2loop.sim import segments

LAG = LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")])


@pytest.mark.parametrize("log_interval", [None, 0.5])
@pytest.mark.parametrize("segment", [1, 5, 7, 50, 100])
def test_rk4_segments_equal_the_unsegmented_run_bit_for_bit(segment, log_interval):
    """Oracle: the unsegmented run (same ticks, same RK4 steps: identical numbers), and ``1 − exp(−(5 − 0.3))``
    at the end."""
    if log_interval and segment % 5:
        pytest.skip("the segment must be a multiple of the 5 ticks between logged rows")
    sc = Scenario(5.0, {"u": Step(0.3, 0.0, 1.0)}, solver=SolverOptions("rk4", step=0.01), tick=0.1,
                  log_interval=log_interval)
    whole = h2loop.simulate(LAG, None, sc)
    parts = h2loop.simulate(LAG, None, sc, segment=segment)
    assert parts.names == whole.names and len(parts.t) == len(whole.t)
    for name in whole.names:
        np.testing.assert_array_equal(parts[name], whole[name], err_msg=name)
    # the step falls on the tick t = 0.3 s (the signal is sampled at the ticks and held)
    assert parts["x [-]"][-1] == pytest.approx(1 - np.exp(-(5.0 - 0.3)), abs=1e-9)


def test_stiff_pi_loop_in_segments_with_the_carried_rosenbrock_w_state():
    """Oracles: the unsegmented ROS34PW2 run (its step size and Jacobian ride in the carry across segments, so
    the numbers agree to rounding) and the analytic ZOH closed loop of the slow mode (the fast mode, −1000/s,
    has settled within every 0.1 s tick to far below the tolerance)."""
    A = [[-0.2, 0.0], [0.0, -1000.0]]
    B = [[0.4], [1000.0]]
    plant = LinearPlant(A, B, states=["y", "z"], inputs=["u"])
    ctrl = PID("y", "r", "u", 0.1, kp=1.5, ki=0.5)
    sc = Scenario(30.0, {"r": 1.0}, solver=SolverOptions("ros34pw2", rtol=1e-9, atol=1e-12))
    whole = h2loop.simulate(plant, ctrl, sc)
    parts = h2loop.simulate(plant, ctrl, sc, segment=64)
    for name in whole.names:
        np.testing.assert_allclose(parts[name], whole[name], rtol=1e-10, atol=1e-13, err_msg=name)
    a, Kg, T, Kp, Ki = np.exp(-0.2 * 0.1), 2.0, 0.1, 1.5, 0.5
    Phi = np.array([[a - Kg * (1 - a) * Kp, Kg * (1 - a) * Ki], [-T, 1.0]])
    z, ys = np.zeros(2), []
    for _ in range(301):
        ys.append(z[0])
        z = Phi @ z + np.array([Kg * (1 - a) * Kp, T])
    np.testing.assert_allclose(parts["y"], ys, atol=1e-7)


def test_one_compiled_segment_serves_every_duration():
    """Oracle: the number of programs compiled for the segment (one per loop structure, not per duration)."""
    ctrl = PID("x", "r", "u", 0.1, kp=2.0, ki=0.7)
    before = segments._segment._cached._cache_size()
    finals = []
    for duration in (2.0, 3.7, 11.0):
        sc = Scenario(duration, {"r": 1.0}, solver=SolverOptions("rk4", step=0.01))
        tr = h2loop.simulate(LAG, ctrl, sc, segment=16)
        assert len(tr.t) == round(duration / 0.1) + 1
        finals.append(h2loop.simulate(LAG, ctrl, sc)["x [-]"][-1] - tr["x [-]"][-1])
    assert segments._segment._cached._cache_size() - before == 1
    assert finals == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, "10"])
def test_bad_segment_is_refused_with_its_valid_range(bad):
    sc = Scenario(1.0, {"u": 1.0}, solver=SolverOptions("rk4", step=0.01), tick=0.1)
    with pytest.raises(H2loopError, match="segment"):
        h2loop.simulate(LAG, None, sc, segment=bad)


def test_segment_must_hold_whole_logging_intervals():
    sc = Scenario(1.0, {"u": 1.0}, solver=SolverOptions("rk4", step=0.01), tick=0.1, log_interval=0.2)
    with pytest.raises(H2loopError, match="multiple of the 2 ticks"):
        h2loop.simulate(LAG, None, sc, segment=3)

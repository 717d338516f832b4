"""Schedules and their sampling by the engine.

Oracles: the definitions (step at the first tick t_n >= time, linear interpolation, ramp slope), and the
bicycle spec's rule that a grade staircase at 40 s and 80 s sampled every 10 ms switches exactly at n = 4000
and n = 8000.
"""

import numpy as np
import pytest

import h2loop
from h2loop.core import Constant, ParameterError, PiecewiseLinear, Ramp, Scenario, SolverOptions, Step, Steps
from h2loop.models import LinearPlant


def test_signal_values():
    assert float(Step(1.0, 2.0, 5.0)(0.999)) == 2.0 and float(Step(1.0, 2.0, 5.0)(1.0)) == 5.0
    s = Steps([0.0, 40.0, 80.0], [0.0, 0.017, 0.026])
    assert [float(s(t)) for t in (0.0, 39.99, 40.0, 79.99, 80.0, 200.0)] == [0, 0, 0.017, 0.017, 0.026, 0.026]
    r = Ramp(2.0, 0.5, initial=1.0, stop=4.0)
    assert [float(r(t)) for t in (0.0, 2.0, 3.0, 4.0, 9.0)] == [1.0, 1.0, 1.5, 2.0, 2.0]
    p = PiecewiseLinear([0.0, 10.0, 20.0], [70.0, 120.0, 200.0])
    assert float(p(5.0)) == 95.0 and float(p(30.0)) == 200.0 and float(Constant(3.0)(7.0)) == 3.0


def test_bad_schedules_name_the_field():
    with pytest.raises(ParameterError, match="strictly increasing"):
        Steps([0.0, 5.0, 5.0], [1, 2, 3])
    with pytest.raises(ParameterError, match="values"):
        PiecewiseLinear([0.0, 1.0], [1.0])


def test_staircase_switches_on_the_exact_sample_index():
    """The 10 ms samples n·0.01 switch at n = 4000 and 8000 exactly, although 0.01 is not exact in binary."""
    plant = LinearPlant([[0.0]], [[1.0]], states=["s"], inputs=["grade"])
    sc = Scenario(120.0, {"grade": Steps([0.0, 40.0, 80.0], [0.0, 0.017, 0.026])}, tick=0.01,
                  solver=SolverOptions("rk4", step=0.01))
    tr = h2loop.simulate(plant, None, sc)
    g = tr["grade"]
    assert g[3999] == 0.0 and g[4000] == 0.017 and g[7999] == 0.017 and g[8000] == 0.026
    # the integral of the held grade is exact: 40 s at 0.017 + 40 s at 0.026
    np.testing.assert_allclose(tr["s"][-1], 40 * 0.017 + 40 * 0.026, rtol=1e-12)

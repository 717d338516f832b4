"""The hybrid fuzzy-PID of seed 001.

Oracles: the parallel PID (a FIS with a constant output 0.5 and Kp = 0.6·Kp_n makes the ideal form of eq. 4
with K_I = Ki/Kp, K_D = Kd/Kp identical to the published PID Kp = 0.3, Ki = 0.386, Kd = 0.042); the FIS
evaluated directly at the scaled inputs (definition of the scheduler); N single runs against one batch.
"""

import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params
from h2loop.controllers import FuzzyPID, MamdaniFIS, kp_scheduler
from h2loop.core import Constant, Scenario, SolverOptions, Steps
from h2loop.core.errors import ParameterError
from h2loop.sim import batch, simulate, stack
from h2loop.systems.conveyor import REFERENCE, build

PS = params.load("maghfiroh2020")
SC = Scenario(30.0, {REFERENCE: Steps([0.0, 15.0], [80.0, 120.0]), "load mass": Constant(0.0)},
              solver=SolverOptions("rk4", step=0.25))


@pytest.fixture(scope="module")
def systems():
    return {k: build(PS.with_overrides({"controller.type": k})) for k in ("pid", "fuzzy_pid")}


def test_constant_gain_fis_equals_pid(systems):
    """Oracle: the published parallel PID; with Kp_n ≡ 0.5 the fuzzy-PID is that PID (to 1e-9 V)."""
    spec = kp_scheduler()
    flat = MamdaniFIS(spec.inputs, spec.output, [(r[0], 3, r[2], r[3]) for r in spec.rules])  # all → MDM
    assert float(flat(0.3, 0.2)) == pytest.approx(0.5, abs=1e-13)
    fz = systems["fuzzy_pid"].controllers[0]
    c = FuzzyPID("speed", REFERENCE, "electrical power", "voltage", 0.5, flat, kp_min=0.0, kp_max=0.6,
                 ki=0.386 / 0.3, kd=0.042 / 0.3, e_scale=float(fz.params["e_scale"]),
                 p_scale=float(fz.params["p_scale"]))
    s = systems["pid"]
    a = simulate(s.plant, c, SC)
    b = simulate(s.plant, s.controllers, SC)
    np.testing.assert_allclose(a["voltage [V]"], b["voltage [V]"], atol=1e-9)


def test_gain_is_the_fis_at_scaled_inputs(systems):
    """Oracle: the scheduler's definition Kp = kp_min + (kp_max - kp_min)·FIS(e/e_scale, p/p_scale)."""
    c = systems["fuzzy_pid"].controllers[0]
    p = c.params
    e, pw = np.array([-30.0, 5.0, 60.0]), np.array([10.0, 40.0, 90.0])
    kn = np.asarray(kp_scheduler().evaluate(error=e / float(p["e_scale"]), power=pw / float(p["p_scale"])))
    lo, hi = float(p["kp_min"]), float(p["kp_max"])
    np.testing.assert_allclose(np.asarray(c.gain(jnp.asarray(e), jnp.asarray(pw), p)), lo + (hi - lo) * kn,
                               atol=1e-15)


def test_batch_of_designs_equals_single_runs(systems):
    """Oracle: N single simulations; one vmapped batch over fuzzy scalings gives the same trajectories."""
    s = systems["fuzzy_pid"]
    c = s.controllers[0]
    designs = [dict(c.params, kp_max=jnp.asarray(v)) for v in (0.4, 0.6, 0.9)]
    tb = batch(s.plant, s.controllers, SC, controller_params=stack(designs))
    for i, d in enumerate(designs):
        ts = simulate(s.plant, s.controllers, SC, controller_params=d)
        np.testing.assert_allclose(tb["speed [rpm]"][i], ts["speed [rpm]"], rtol=1e-12, atol=1e-10)


def test_bad_arguments_raise():
    """Oracle: the documented valid ranges."""
    with pytest.raises(ParameterError, match="e_scale"):
        FuzzyPID("speed", REFERENCE, "electrical power", "voltage", 0.5, e_scale=0.0)
    with pytest.raises(ParameterError, match="sample_time"):
        FuzzyPID("speed", REFERENCE, "electrical power", "voltage", 0.0)

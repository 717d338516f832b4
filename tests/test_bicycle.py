"""The fuel-cell pedal-assist bicycle (models.bicycle, models.dc_motor, controllers.pas_pi, systems.bicycle)
against the reference specification of parameter set hung2020 (ebike spec, sections 2, 5 and 6)."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params, sim
from h2loop.controllers.pas_pi import PasPI
from h2loop.core import AbstractPlant, ParameterError, Scenario, SolverOptions, Variable
from h2loop.core.composite import Composite
from h2loop.core.declare import make
from h2loop.models import dc_motor
from h2loop.models.ebike import ebike
from h2loop.systems import bicycle as bike_system

RK4 = SolverOptions("rk4", 1e-3)
FLOORS = {"x": 1.0, "v": 0.1, "E": 1.0, "n": 1e-6, "vmax": 0.1, "fmax": 1.0, "P": 1.0}
# Spec section 6, independent implementation (RK4 at 1 ms, CODATA R and F).
REFERENCE = {
    "flat": dict(x=1123.60022801, v=10.1890791548, E=45238.5702491, n=0.296194785588, vmax=10.1941242,
                 fmax=74.1194851, P=(353.060391, 346.101593, 346.088602, 346.089215)),
    "slope_pi": dict(x=1132.73511900, v=10.1929231006, E=73708.1800519, n=0.524564871117, vmax=10.2927622,
                     fmax=74.1200640, P=(346.183706, 608.060649, 763.014340, 763.015915)),
}


def _system(**overrides):
    return bike_system.build(params.load("hung2020").with_overrides(overrides))


def _scenario(grade, duration=120.0):
    return Scenario(duration, {"grade": grade}, solver=RK4)


@pytest.fixture(scope="module")
def runs():
    out = {}
    s = _system()
    out["flat"] = s.postprocess(sim.simulate(s.plant, s.controllers, _scenario(s.signals["grade"])))
    slope = _scenario(bike_system.slope_staircase())
    out["slope"] = s.postprocess(sim.simulate(s.plant, s.controllers, slope))
    s = _system(**{"controller.speed_control": True})
    out["slope_pi"] = s.postprocess(sim.simulate(s.plant, s.controllers,
                                                 _scenario(bike_system.slope_staircase())))
    return out


def _quantities(traj):
    m = bike_system.metrics(traj.columns)
    return dict(x=m["final distance [m]"], v=m["final speed [m/s]"], E=m["final stack energy [J]"],
                n=m["final hydrogen used [mol]"], vmax=m["max speed [m/s]"],
                fmax=m["max propulsion force [N]"],
                P=(m["mean stack power flat [W]"], m["mean stack power grade 1.7 % [W]"],
                   m["mean stack power grade 2.6 % [W]"], m["mean stack power sweep [W]"]))


@pytest.mark.parametrize("case", ["flat", "slope_pi"])
def test_reference_values_of_the_spec(runs, case):
    """Oracle: independent implementation of the spec, section 6 table (RK4 1 ms); required <= 1e-6 with
    the spec's floors, an RK4 implementation reaches ~1e-9 (the table's printed digits)."""
    got, ref = _quantities(runs[case]), REFERENCE[case]
    for key, r in ref.items():
        a, b = np.atleast_1d(got[key]), np.atleast_1d(r)
        rel = np.abs(a - b) / np.maximum(np.abs(b), FLOORS[key])
        assert np.all(rel < 1e-8), (key, a, b, rel)


def test_grade_switches_exactly_at_samples_4000_and_8000(runs):
    """Oracle: spec section 2, G_n = 0 for n < 4000, 0.017 for 4000 <= n < 8000, 0.026 from n = 8000."""
    g = runs["slope"]["grade [-]"]
    assert g.shape == (12001,)
    assert np.all(g[:4000] == 0.0) and np.all(g[4000:8000] == 0.017) and np.all(g[8000:] == 0.026)


def test_controller_first_sample(runs):
    """Oracle: spec section 2, tau_bar_0 = (T_s/tau_f) L_c F_h = 0.4375 N m, so s_0 = 0.04375; d_0 = s_0
    (no speed control, d_lim not active at rest)."""
    tr = runs["flat"]
    assert tr["assist level [-]"][0] == pytest.approx(0.04375, rel=1e-14)
    assert tr["converter ratio [-]"][0] == pytest.approx(0.04375, rel=1e-14)
    assert tr["speed [m/s]"][0] == 0.0


def test_speed_drops_without_control(runs):
    """Oracle: spec section 5.5 / paper section 3.4, drops of 10.7 % and 16.7 % (calibration targets, matched
    within 0.5 percentage points by the ripple-averaged fit of spec section 4)."""
    m = bike_system.metrics(runs["slope"].columns)
    assert m["speed drop grade 1.7 % [-]"] == pytest.approx(0.107, abs=0.005)
    assert m["speed drop grade 2.6 % [-]"] == pytest.approx(0.167, abs=0.005)


def test_pi_holds_speed_and_flows_of_the_spec(runs):
    """Oracle: spec section 5.1, the reference model needs 2.4 / 4.6 / 6.1 lpm of H2 for the three stages
    with PI; the speed is held near v_ref = 10.19 m/s."""
    m = bike_system.metrics(runs["slope_pi"].columns)
    flows = [m[f"mean hydrogen flow {w} [lpm]"] for w in ("flat", "grade 1.7 %", "grade 2.6 %")]
    assert [round(float(f), 1) for f in flows] == [2.4, 4.6, 6.1]
    for w in ("flat", "grade 1.7 %", "grade 2.6 %"):
        assert m[f"mean speed {w} [m/s]"] == pytest.approx(10.19, abs=0.05)


class _Ledger(AbstractPlant):
    """Test-only wrapper: the bicycle plus integrators of the power terms of the spec's energy balance and
    of the current removed by the post-step clamp."""

    inner: Composite
    params: dict
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)

    def __init__(self, inner):
        self.inner, self.params = inner, inner.params
        names = ("copper loss", "friction loss", "resistance work", "slope work", "rider work", "clamped")
        self.states = inner.states + tuple(Variable(n, "J") for n in names)
        self.inputs, self.outputs = inner.inputs, inner.outputs

    def f(self, t, x, u, p):
        q = self.inner.named_outputs(t, x[:6], u, p)
        omega = q["wheel speed [rad/s]"]
        power = jnp.stack([p["motor"]["resistance"] * x[3] ** 2,
                           p["motor"]["viscous_friction"] * omega ** 2,
                           (q["wind force [N]"] + q["rolling force [N]"]) * x[1], q["slope force [N]"] * x[1],
                           q["rider torque [N m]"] * omega, 0.0])
        return jnp.concatenate([self.inner.f(t, x[:6], u, p), power])

    def g(self, t, x, u, p):
        return self.inner.g(t, x[:6], u, p)

    def constrain(self, x, p):
        return x.at[:6].set(self.inner.constrain(x[:6], p)).at[11].add(jnp.maximum(-x[3], 0.0))


def test_energy_balance_of_a_run(runs):
    """Oracle: conservation of energy, spec section 6, exactly as written there:
    E_fc = (1 - eta_dc) E_fc + ∫R_a i_a² + ½ L_a i_a² + ∫B_1 ω² + ∫(F_w + F_r) v + W_s + ½(M + J/R_w²) v²
    - ∫T_r ω, with W_s = ∫F_s v dt = M g Σ G Δx, on the slope + PI run (the clamp never acts there), to
    1e-6 relative at RK4 1 ms. The integrals are auxiliary RK4 states of a test-only wrapper plant."""
    s = _system(**{"controller.speed_control": True})
    tr = sim.simulate(_Ledger(s.plant), s.controllers, _scenario(bike_system.slope_staircase()))
    p = s.plant.params
    assert np.max(tr["clamped [J]"]) == 0.0  # the one-quadrant projection never acted
    e_fc, v, i_a = tr["stack energy [J]"][-1], tr["speed [m/s]"][-1], tr["armature current [A]"][-1]
    b = p["bike"]
    m = b["bike"]["mass"] + b["rider"]["mass"]
    m_eff = m + p["motor"]["inertia"] / b["bike"]["wheel_radius"] ** 2
    rhs = ((1 - p["converter"]["efficiency"]) * e_fc + tr["copper loss [J]"][-1]
           + 0.5 * p["motor"]["inductance"] * i_a ** 2 + tr["friction loss [J]"][-1]
           + tr["resistance work [J]"][-1] + tr["slope work [J]"][-1] + 0.5 * m_eff * v ** 2
           - tr["rider work [J]"][-1])
    assert rhs == pytest.approx(e_fc, rel=1e-6)
    assert abs(rhs - e_fc) / e_fc < 1e-9
    x = tr["distance [m]"]
    w_s = m * b["constants"]["gravity"] * (0.017 * (x[8000] - x[4000]) + 0.026 * (x[-1] - x[8000]))
    assert tr["slope work [J]"][-1] == pytest.approx(w_s, rel=1e-9)
    np.testing.assert_allclose(tr["stack energy [J]"], runs["slope_pi"]["stack energy [J]"], rtol=1e-13)


@pytest.fixture(scope="module")
def design_batch():
    """The spec's table points: k = 10, 20, 30, 40 at 1.5 bar, 1.0 / 3.5 bar at k = 40 (one vmapped run)."""
    s = _system()
    designs = [(10, 1.5), (20, 1.5), (30, 1.5), (40, 1.5), (40, 1.0), (40, 3.5)]
    pp = sim.stack([s.values_for({"plant.stack.cells": k, "plant.stack.fuel_pressure": pf})[0] for k, pf in designs])
    tr = sim.batch(s.plant, s.controllers, _scenario(s.signals["grade"]), plant_params=pp)
    return bike_system.with_outputs(tr, s.plant, pp)


def test_batch_equals_single_run(design_batch, runs):
    """Oracle: the single run of the same design (vmap must not change a number)."""
    single = runs["flat"]
    for key in ("distance [m]", "speed [m/s]", "stack energy [J]", "hydrogen used [mol]"):
        np.testing.assert_allclose(design_batch[key][3], single[key], rtol=1e-12, atol=1e-12)


def test_cell_and_pressure_sweep_of_the_spec(design_batch):
    """Oracle: spec section 5.2, the reference gives P_fc = 0 / 48 / 164 / 346 W for k = 10..40 ([110, 120) s
    means); section 5.4, 1.0 -> 3.5 bar gives +5.6 % P_fc, +1.6 % speed and +1.4 % distance."""
    m = bike_system.metrics(design_batch.columns)
    p = m["mean stack power sweep [W]"]
    assert [round(float(v)) for v in p[:4]] == [0, 48, 164, 346]
    assert round(100 * (p[5] / p[4] - 1), 1) == 5.6
    assert round(100 * (m["max speed [m/s]"][5] / m["max speed [m/s]"][4] - 1), 1) == 1.6
    assert round(100 * (m["final distance [m]"][5] / m["final distance [m]"][4] - 1), 1) == 1.4


def test_diode_regime_keeps_current_non_negative(design_batch):
    """Oracle: the one-quadrant converter (spec section 2): with k = 10 the back-EMF exceeds the stack
    voltage above ~3.7 m/s; the current never reverses and the stack never absorbs power."""
    assert np.all(design_batch["armature current [A]"] >= 0.0)
    assert np.all(design_batch["stack power [W]"] >= 0.0)
    v10 = design_batch["speed [m/s]"][0]
    assert 3.6 < v10[-1] < 3.9
    assert np.all(design_batch.status == 0)


def test_one_quadrant_rule():
    """Oracle: spec section 2, di_a/dt := 0 iff i_a <= 0 and U_a <= K_b ω (else eq. 9)."""
    m = {"back_emf_constant": 0.9, "resistance": 0.5, "inductance": 2e-3, "inertia": 0.02,
         "viscous_friction": 0.005}
    assert float(dc_motor.armature_current_rate(0.0, 10.0, 20.0, m)) == 0.0
    assert float(dc_motor.armature_current_rate(-1.0, 10.0, 20.0, m)) == 0.0
    assert float(dc_motor.armature_current_rate(0.0, 20.0, 20.0, m)) == pytest.approx(1000.0)
    assert float(dc_motor.armature_current_rate(2.0, 10.0, 20.0, m)) == pytest.approx((10 - 1 - 18) / 2e-3)


def test_outputs_after_the_run_equal_outputs_in_the_engine(runs):
    """Oracle: the same plant logging every output inside the engine (g at t_n+ with the held inputs)."""
    s = _system()
    full = ebike(params.load("hung2020"), logged=None)
    tr = sim.simulate(full, s.controllers, _scenario(bike_system.slope_staircase(), duration=20.0))
    lean = runs["slope"]
    for label in ("stack power [W]", "propulsion force [N]", "hydrogen flow [SLPM]", "air flow [lpm]",
                  "stack current [A]"):
        np.testing.assert_allclose(lean[label][:2001], tr[label], rtol=1e-12, atol=1e-9)


def test_adaptive_integrator_agrees(runs):
    """Oracle: an independent integrator, diffrax Tsit5 (rtol 1e-8) restarted on every 10 ms sample with d and
    G held; spec section 6: adaptive integrators reach <= 1e-5 against RK4 at 1 ms."""
    s = _system(**{"controller.speed_control": True})
    sc = Scenario(120.0, {"grade": bike_system.slope_staircase()},
                  solver=SolverOptions("tsit5", rtol=1e-8, atol=1e-10))
    tr = sim.simulate(s.plant, s.controllers, sc)
    for key in ("distance [m]", "speed [m/s]", "stack energy [J]", "hydrogen used [mol]"):
        assert tr[key][-1] == pytest.approx(runs["slope_pi"][key][-1], rel=1e-5), key


def test_bad_parameters_are_rejected():
    """Oracle: the validity rules of the models (ParameterError naming the key and the range)."""
    values = params.load("hung2020").values()
    with pytest.raises(ParameterError, match=r"plant\.motor\.inductance"):
        ebike({**values, "plant.motor.inductance": 0.0})
    with pytest.raises(ParameterError, match=r"plant\.stack\.fuel_pressure"):
        ebike({**values, "plant.stack.fuel_pressure": -1.0})
    with pytest.raises(ParameterError, match=r"controller\.pas\.filter_time"):
        make(PasPI, {**values, "controller.pas.filter_time": 0.0}, "controller")


def test_rhs_is_differentiable():
    """Oracle: central finite differences of the right-hand side (jit/grad-ability of the model)."""
    s = _system()
    x = jnp.array([10.0, 8.0, 0.3, 12.0, 100.0, 0.01])  # (x, v, θ, i_a, E, n_H2)
    u = jnp.array([0.9, 0.017])
    p = jax.tree_util.tree_map(jnp.asarray, s.plant.params)
    jac = jax.jacfwd(lambda z: s.plant.f(0.0, z, u, p))(x)
    h = 1e-6
    for i in (1, 2, 3):
        e = jnp.zeros(6).at[i].set(h)
        fd = (s.plant.f(0.0, x + e, u, p) - s.plant.f(0.0, x - e, u, p)) / (2 * h)
        np.testing.assert_allclose(jac[:, i], fd, rtol=1e-6, atol=1e-6)

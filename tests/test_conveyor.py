"""The conveyor plant of seed 001 and its system.

Oracles: the identified model eq. (1) of Maghfiroh et al. (2020) read in discrete time (DC gain 1/0.06, poles
0.9424 and -0.0424, 12 V → 200 rpm); the analytic solution of the first-order motor under constant voltage
(speed, current and ∫u·i dt in closed form); the analytic steady state under a belt load; python-control's
``sample_system`` (ZOH) of the linear plant.
"""

import numpy as np
import pytest

from h2loop import params
from h2loop.core import Constant, Scenario, SolverOptions
from h2loop.core.errors import ParameterError
from h2loop.models.conveyor import (
    IDENTIFIED_A,
    RPM_PER_RAD_S,
    ConveyorPlant,
    identified_step,
    motor_constants,
)
from h2loop.sim import simulate
from h2loop.systems.conveyor import REFERENCE, build, controller_from, plant_from

control = pytest.importorskip("control")
PS = params.load("maghfiroh2020")


@pytest.fixture(scope="module")
def plant():
    return plant_from(PS)


def test_identified_model_discrete_reading():
    """Oracle: eq. (1) in discrete time, DC gain 1/(1 - 0.9 - 0.04) = 16.67 rpm/V; continuous reading
    unstable."""
    z = np.sort(np.linalg.eigvals(IDENTIFIED_A))
    np.testing.assert_allclose(z, [-0.0424428900898052, 0.9424428900898052], atol=1e-15)
    assert identified_step(12.0, 2000)[-1] == pytest.approx(200.0, rel=1e-9)
    assert np.max(z) > 0  # read as continuous time, an eigenvalue in the right half plane


def test_plant_keeps_dc_gain_and_dominant_pole(plant):
    """Oracle: python-control sample_system (ZOH, Ts = 0.5 s) of the linear speed dynamics: pole 0.942443,
    DC gain 200 rpm / 12 V; the sampled step stays within 4.5 % of eq. (1)'s final value."""
    p = {k: float(v) for k, v in plant.constants(plant.params).items()}
    a = -(p["k"] ** 2 / p["R"] + p["b"]) / p["J"]
    bu = p["k"] / p["R"] / p["J"]
    sysd = control.sample_system(control.ss([[a]], [[bu]], [[RPM_PER_RAD_S]], [[0]]), 0.5, method="zoh")
    assert np.real(control.poles(sysd))[0] == pytest.approx(PS["plant.identified.dominant_pole"], rel=1e-12)
    assert control.dcgain(sysd) == pytest.approx(200.0 / 12.0, rel=1e-12)
    traj = simulate(plant, None, Scenario(60.0, {"voltage": Constant(6.0), "load mass": Constant(0.0)},
                                          solver=SolverOptions("rk4", step=0.05), tick=0.5))
    ref = identified_step(6.0, 121)
    assert np.max(np.abs(traj["speed [rpm]"] - ref)) < 0.045 * 100.0


def test_constant_voltage_analytic_energy(plant):
    """Oracle: ω(t) = ω∞(1 - e^{-t/τ}), i = (u - kω)/R, E = (u/R)(uT - kω∞(T - τ(1 - e^{-T/τ}))) (rel
    1e-9)."""
    p = {k: float(v) for k, v in plant.constants(plant.params).items()}
    u, T = 9.0, 30.0
    c = p["k"] ** 2 / p["R"] + p["b"]
    tau, w_inf = p["J"] / c, p["k"] * u / p["R"] / c
    traj = simulate(plant, None, Scenario(T, {"voltage": Constant(u), "load mass": Constant(0.0)},
                                          solver=SolverOptions("rk4", step=0.01), tick=0.5))
    t = traj.t
    w = w_inf * (1 - np.exp(-t / tau))
    np.testing.assert_allclose(traj["shaft speed"], w, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(traj["current"], (u - p["k"] * w) / p["R"], rtol=1e-9, atol=1e-9)
    E = u / p["R"] * (u * T - p["k"] * w_inf * (T - tau * (1 - np.exp(-T / tau))))
    assert traj["energy [J]"][-1] == pytest.approx(E, rel=1e-9)


def test_energy_without_regeneration_analytic(plant):
    """Oracle: the constant-voltage solution from a speed above the back-EMF speed u/k: ω = ω∞ + (ω0 − ω∞)e^{-t/τ},
    i = (u − kω)/R < 0 until t_z = τ ln((ω0 − ω∞)/(u/k − ω∞)); E credits the regenerated part, E⁺ = ∫ u i⁺ dt
    starts at t_z: E⁺ = (u/R)[u (T − t_z) − k (ω∞ (T − t_z) + (ω0 − ω∞) τ (e^{-t_z/τ} − e^{-T/τ}))] (rel 1e-6: the
    i⁺ kink inside one RK4 step); the system's summary reports both (maghfiroh2020, item 7 of the hybrid issue)."""
    p = {k: float(v) for k, v in plant.constants(plant.params).items()}
    u, T = 6.0, 30.0
    c = p["k"] ** 2 / p["R"] + p["b"]
    tau, w_inf = p["J"] / c, p["k"] * u / p["R"] / c
    w0 = 1.5 * u / p["k"]
    traj = simulate(plant, None, Scenario(T, {"voltage": Constant(u), "load mass": Constant(0.0)},
                                          initial_state={"shaft speed": w0},
                                          solver=SolverOptions("rk4", step=0.01), tick=0.5))

    def e_from(t0):
        return u / p["R"] * (u * (T - t0) - p["k"] * (w_inf * (T - t0) + (w0 - w_inf) * tau *
                                                      (np.exp(-t0 / tau) - np.exp(-T / tau))))

    t_z = tau * np.log((w0 - w_inf) / (u / p["k"] - w_inf))
    assert 0 < t_z < T
    assert traj["energy [J]"][-1] == pytest.approx(e_from(0.0), rel=1e-9)
    assert traj["energy without regeneration [J]"][-1] == pytest.approx(e_from(t_z), rel=1e-6)
    assert e_from(t_z) > e_from(0.0)
    s = build(PS)
    run = simulate(s.plant, s.controllers, Scenario(10.0, s.signals, solver=SolverOptions("rk4", step=0.01)))
    summ = s.summarize(run)
    e_plus = run["energy without regeneration [J]"]
    assert summ["Energy without regeneration"] == float(e_plus[-1] - e_plus[0]) >= summ["Energy"]


def test_saturation_and_load_steady_state(plant):
    """Oracle: the steady state (k u/R - μ m g r)/(k²/R + b) with u clipped to 12 V; 12 V gives 200 rpm."""
    p = {k: float(v) for k, v in plant.constants(plant.params).items()}
    m = 3.0
    traj = simulate(plant, None, Scenario(150.0, {"voltage": Constant(20.0), "load mass": Constant(m)},
                                          solver=SolverOptions("rk4", step=0.5), tick=0.5))
    w = (p["k"] * 12.0 / p["R"] - p["mu"] * m * 9.80665 * p["r"]) / (p["k"] ** 2 / p["R"] + p["b"])
    assert traj["shaft speed"][-1] == pytest.approx(w, rel=1e-6)
    assert traj["applied voltage"][-1] == 12.0
    unloaded = (p["k"] * 12.0 / p["R"]) / (p["k"] ** 2 / p["R"] + p["b"]) * RPM_PER_RAD_S
    assert unloaded == pytest.approx(200.0, rel=1e-12)


def test_motor_constants_reproduce_assumptions():
    """Oracle: the stated assumptions (stall 5.5 A at 12 V, no-load 3.14 A at 200 rpm) recovered exactly."""
    R, k, b, J = motor_constants(200 / 12, 8.0, 5.5, 12.0, 3.14)
    assert 12.0 / R == pytest.approx(5.5)
    w = 200 / RPM_PER_RAD_S
    assert (12.0 - k * w) / R == pytest.approx(3.14)
    assert k * (12.0 - k * w) / R == pytest.approx(b * w)
    with pytest.raises(ParameterError, match="motor constant"):
        motor_constants(200 / 12, 8.0, 5.5, 12.0, 6.0)
    with pytest.raises(ParameterError, match="R"):
        ConveyorPlant(-1.0, 0.2, 0.01, 0.1)


def test_system_builds_every_controller_and_rejects_unknown():
    """Oracle: the parameter set's choices; an unknown type names the key and the valid choices."""
    for kind in ("pid", "lqr", "fuzzy_pid"):
        s = build(PS.with_overrides({"controller.type": kind}))
        assert s.controllers[0].outputs[0].name == "voltage"
    with pytest.raises(ParameterError, match="controller.type"):
        PS.with_overrides({"controller.type": "mpc"})
    with pytest.raises(ParameterError, match="controller.type"):
        controller_from(PS, "mpc")


def test_lqr_loop_reaches_set_point():
    """Oracle: the feed-forward N_r = 2.17 of eq. (1) and equal DC gains of eq. (1) and the plant: 100 rpm
    is reached without integral action (to 1e-6 rpm)."""
    s = build(PS.with_overrides({"controller.type": "lqr"}))
    assert float(s.controllers[0].params["nr"]) == pytest.approx(2.17, rel=1e-12)
    sc = Scenario(80.0, {REFERENCE: Constant(100.0), "load mass": Constant(0.0)},
                  solver=SolverOptions("rk4", step=0.25))
    traj = simulate(s.plant, s.controllers, sc)
    assert traj["speed [rpm]"][-1] == pytest.approx(100.0, abs=1e-6)


def test_calibrated_component_equals_the_constant_model():
    """Oracle: ConveyorPlant with R, k, b, J from motor_constants in Python floats (the model before the
    conveyor declared its parameters): the component's constants and its f and g agree to 1e-14 relative at
    random states and inputs (the constants are now computed in the equations, by the same arithmetic)."""
    import math

    plant = plant_from(PS)
    tau = -PS["controller.sample_time"] / math.log(PS["plant.identified.dominant_pole"])
    R, k, b, J = motor_constants(PS["plant.identified.dc_gain"], tau, PS["plant.motor.stall_current"],
                                 PS["plant.motor.voltage"], PS["plant.motor.no_load_current"])
    c = {key: float(v) for key, v in plant.constants(plant.params).items()}
    np.testing.assert_allclose([c["R"], c["k"], c["b"], c["J"]], [R, k, b, J], rtol=1e-14, atol=0)
    ref = ConveyorPlant(R, k, b, J, drum_radius=PS["plant.drum_radius"], belt_friction=PS["plant.belt_friction"],
                        v_min=0.0, v_max=PS["plant.motor.voltage"])
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = np.array([rng.uniform(0.0, 25.0), rng.uniform(0.0, 100.0)])
        u = np.array([rng.uniform(-2.0, 14.0), rng.uniform(0.0, 5.0)])
        np.testing.assert_allclose(plant.f(0.0, x, u, plant.params), ref.f(0.0, x, u, ref.params), rtol=1e-14,
                                   atol=1e-300)
        np.testing.assert_allclose(plant.g(0.0, x, u, plant.params), ref.g(0.0, x, u, ref.params), rtol=1e-14,
                                   atol=1e-300)

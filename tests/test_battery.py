"""The battery (models.battery) and the DC bus (models.dc_bus) against analytic solutions, the reference
values of hybrid.md §2-3 and conservation of charge and energy."""

import numpy as np
import pytest

from h2loop import params, sim
from h2loop.core import ParameterError, Scenario, SolverOptions
from h2loop.core.declare import make
from h2loop.core.signal import Constant
from h2loop.models.battery import Battery, pack_values
from h2loop.models.dc_bus import DcBus, bus_voltage
from h2loop.models.hybrid import hybrid_bicycle

PS = params.load("hung2020_hybrid")


def _linear_cell(**kw):
    """One-column tables: OCV linear in z, constant R0, R1, C1 (so the RC response has a closed form)."""
    p = {"series": 10.0, "parallel": 2.0, "capacity": 5.0, "reference_capacity": 5.0, "r0_factor": 1.0,
         "r1_factor": 1.0, "c1_factor": 1.0, "coulombic_efficiency": 0.98, "temperature": 293.15,
         "soc_breakpoints": [0.0, 1.0], "temperature_breakpoints": [293.15], "ocv_table": [[3.4], [4.2]],
         "r0_table": [[0.01], [0.01]], "r1_table": [[0.004], [0.004]], "c1_table": [[2500.0], [2500.0]],
         "ambient_temperature": 298.15, "heat_capacity": 15.0, "conductance": 2.0, "max_discharge_rate": 5.0,
         "max_charge_rate": 1.0, "max_cell_voltage": 4.2, "min_cell_voltage": 3.0, "soc_min": 0.3, "soc_max": 0.9}
    thermal = kw.pop("thermal", False)
    p.update(kw)
    return Battery(p, initial_soc=0.6, thermal=thermal)


@pytest.mark.parametrize("current", [12.0, -7.0])
def test_step_response_matches_the_rc_solution(current):
    """Oracle: closed form of a constant-current step on R0 + R1||C1 with a linear OCV:
    z = z0 − η I t/(3600 Q_p), V_1 = I R1_p (1 − e^(−t/τ)), τ = R1_p C1_p, V_t = U_oc,p(z) − V_1 − R0_p I,
    and the accounting integrals in closed form (E_bch = ∫U_oc I dt, E_bl = ∫(R0 I² + V_1 I) dt)."""
    b = _linear_cell()
    ns, n_p, q = 10.0, 2.0, 10.0
    r0, r1, c1 = ns / n_p * 0.01, ns / n_p * 0.004, n_p / ns * 2500.0
    tau = r1 * c1
    scen = Scenario(30.0, {"current": Constant(current)}, solver=SolverOptions("rk4", 0.01), tick=0.1)
    tr = sim.simulate(b, None, scen)
    t = tr["time [s]"]
    eta = 1.0 if current > 0 else 0.98
    z = 0.6 - eta * current * t / (3600 * q)
    v1 = current * r1 * (1 - np.exp(-t / tau))
    ocv = ns * (3.4 + 0.8 * z)
    np.testing.assert_allclose(tr["SOC [-]"], z, rtol=1e-12)
    np.testing.assert_allclose(tr["RC voltage [V]"], v1, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(tr["terminal voltage [V]"], ocv - v1 - r0 * current, rtol=1e-12)
    e_chem = ns * current * (3.4 * t + 0.8 * (0.6 * t - eta * current * t ** 2 / (7200 * q)))
    int_v1 = current * r1 * (t - tau * (1 - np.exp(-t / tau)))
    e_loss = r0 * current ** 2 * t + current * int_v1
    np.testing.assert_allclose(tr["chemical energy [J]"], e_chem, rtol=1e-10)
    np.testing.assert_allclose(tr["loss energy [J]"], e_loss, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(tr["energy [J]"], e_chem - e_loss, rtol=1e-10)
    np.testing.assert_allclose(tr["throughput [A h]"], abs(current) * t / 3600, rtol=1e-12)


def test_pack_reference_values():
    """Oracle: hybrid.md §2 reference (N_s = 10, Q_p = 8 Ah, 20 °C, z = 0.7): U_oc,p = 38.8326 V,
    R0_p = 0.28591875 Ω, R1_p = 0.0745875 Ω, C1_p = 887.5497 F, τ = 66.200 s, τ over z in 30.0-106.0 s."""
    b = make(Battery, PS, "plant.battery")
    q = pack_values(0.7, b.params, np)
    assert q["ocv"] == pytest.approx(38.8326, rel=1e-12)
    assert q["r0"] == pytest.approx(0.28591875, rel=1e-12)
    assert q["r1"] == pytest.approx(0.0745875, rel=1e-12)
    assert q["c1"] == pytest.approx(887.5497, rel=1e-7)
    assert q["r1"] * q["c1"] == pytest.approx(66.200, abs=5e-4)
    taus = [float(pack_values(z, b.params, np)["r1"] * pack_values(z, b.params, np)["c1"])
            for z in np.linspace(0, 1, 401)]
    assert min(taus) == pytest.approx(30.0, abs=0.05) and max(taus) == pytest.approx(106.0, abs=0.05)


def test_temperature_interpolation_and_clamping():
    """Oracle: the table lookup rule (linear in z, then linear in T; both clamped): at 30 °C halfway between the
    20 and 40 °C columns; at z = 1.2 and 50 °C the corner value 4.1930 V per cell."""
    p = make(Battery, PS, "plant.battery").params
    half = pack_values(0.5, p, np, temp=303.15)["ocv"]
    assert half == pytest.approx(10 * (3.7127 + 3.7213) / 2, rel=1e-12)
    assert pack_values(1.2, p, np, temp=323.15)["ocv"] == pytest.approx(41.930, rel=1e-12)


@pytest.mark.parametrize(("i_md", "p_fc", "v_ref", "i_ref"), [
    (20.0, 0.0, 33.114225, 20.0), (20.0, 500.0, 36.804319, 7.093906), (5.0, 500.0, 40.736875, -6.660197)])
def test_bus_reference_values_and_power_balance(i_md, p_fc, v_ref, i_ref):
    """Oracle: hybrid.md §3 check values of eq. (1) (8 Ah, z = 0.7, V_1 = 0, η_fc = 0.95) and the exact power
    balance η_fc P_fc + P_b = V_bus I_md (KCL at the node times V_bus)."""
    q = pack_values(0.7, make(Battery, PS, "plant.battery").params, np)
    v = bus_voltage(q["ocv"], q["r0"], i_md, 0.95 * p_fc, np)
    out = DcBus().evaluate_outputs(0.0, np.zeros(1), np.array([q["ocv"], q["r0"], i_md, 0.95 * p_fc]), {}, np)
    assert v == pytest.approx(v_ref, abs=5e-7) and out[1] == pytest.approx(i_ref, abs=5e-7)
    assert 0.95 * p_fc + out[2] == pytest.approx(v * i_md, rel=1e-13)


def test_bad_tables_and_factors_name_the_key():
    """Oracle: the boundary contract (key, value and valid range in the message)."""
    with pytest.raises(ParameterError, match=r"plant.battery.capacity = -1.0 .*\(0, inf\)"):
        _linear_cell(capacity=-1.0)
    with pytest.raises(ParameterError, match="plant.battery.r0_table"):
        _linear_cell(r0_table=[[0.01], [-0.01]])
    with pytest.raises(ParameterError, match="plant.battery.soc_breakpoints"):
        _linear_cell(soc_breakpoints=[1.0, 0.0])


def test_thermal_state_matches_the_analytic_solution_at_constant_current():
    """Oracle: closed form of C_th dΘ/dt = R0 I² + V_1²/R1 − G Θ (Θ = T_b − T_amb, Θ(0) = 0) with constant tables
    and V_1 = I R1 (1 − e^(−t/τ)): the forcing a + b (1 − 2 e^(−t/τ) + e^(−2t/τ)), a = R0 I², b = R1 I², gives
    Θ = (a + b)/G (1 − e^(−κt)) − 2b/(C(κ − 1/τ)) (e^(−t/τ) − e^(−κt)) + b/(C(κ − 2/τ)) (e^(−2t/τ) − e^(−κt)),
    κ = G/C, C = c_Q N_s N_p Q_c (hybrid.md §2)."""
    current = 40.0
    b = _linear_cell(thermal=True)
    assert [v.name for v in b.states][-1] == "temperature"
    ns, n_p = 10.0, 2.0
    r0, r1, c1 = ns / n_p * 0.01, ns / n_p * 0.004, n_p / ns * 2500.0
    tau, cap, g = r1 * c1, 15.0 * ns * n_p * 5.0, 2.0
    kappa = g / cap
    scen = Scenario(600.0, {"current": Constant(current)}, solver=SolverOptions("rk4", 0.01), tick=0.1)
    tr = sim.simulate(b, None, scen)
    t = tr["time [s]"]
    a, bb = r0 * current ** 2, r1 * current ** 2
    theta = ((a + bb) / g * (1 - np.exp(-kappa * t))
             - 2 * bb / (cap * (kappa - 1 / tau)) * (np.exp(-t / tau) - np.exp(-kappa * t))
             + bb / (cap * (kappa - 2 / tau)) * (np.exp(-2 * t / tau) - np.exp(-kappa * t)))
    np.testing.assert_allclose(tr["temperature [K]"] - 298.15, theta, rtol=1e-9, atol=1e-12)
    assert theta[-1] > 1.0  # the pack warmed by more than a kelvin: the test can see the heat


def test_thermal_energy_balance_with_temperature_dependent_resistances():
    """Oracle: conservation of energy of the lumped pack with R0(T), R1(T) (two temperature columns, constant
    C1, constant current): E_bl − ½ C1 V_1(t_f)² = ∫ (R0 I² + V_1²/R1) dt = C_th (T_f − T_0) + G ∫ (T_b − T_amb) dt
    (since ∫ V_1 I dt = ½ C1 V_1² + ∫ V_1²/R1 dt); the integral of the logged temperature by the trapezoid rule.
    The resistances are then the tables' at the logged temperature (linear between columns, constant outside)."""
    tabs = {"temperature_breakpoints": [278.15, 313.15], "r0_table": [[0.02, 0.01], [0.02, 0.01]],
            "r1_table": [[0.008, 0.002], [0.008, 0.002]], "c1_table": [[2500.0, 2500.0], [2500.0, 2500.0]],
            "ocv_table": [[3.4, 3.4], [4.2, 4.2]], "ambient_temperature": 283.15, "heat_capacity": 5.0}
    b = _linear_cell(thermal=True, **tabs)
    scen = Scenario(900.0, {"current": Constant(30.0)}, solver=SolverOptions("rk4", 0.01), tick=0.1)
    tr = sim.simulate(b, None, scen)
    t, temp = tr["time [s]"], tr["temperature [K]"]
    cap, g, c1 = 5.0 * 10 * 2 * 5.0, 2.0, 2.0 / 10 * 2500.0
    heat_in = tr["loss energy [J]"][-1] - 0.5 * c1 * tr["RC voltage [V]"][-1] ** 2
    heat_out = cap * (temp[-1] - temp[0]) + g * np.trapezoid(temp - 283.15, t)
    assert temp[-1] - temp[0] > 5.0
    assert heat_out == pytest.approx(heat_in, rel=1e-6)
    frac = np.clip((temp - 278.15) / 35.0, 0.0, 1.0)
    np.testing.assert_allclose(tr["series resistance [Ohm]"], 5.0 * (0.02 + frac * (0.01 - 0.02)), rtol=1e-12)
    cold = pack_values(0.5, make(Battery, PS, "plant.battery").params, np, temp=263.15)
    assert cold["ocv"] == pytest.approx(10 * 3.7066, rel=1e-12)  # constant below 278.15 K


def test_hybrid_bicycle_thermal_key_adds_the_temperature_state():
    """Oracle: hybrid.md §2/§10: ``plant.battery.thermal`` adds ``battery temperature [K]`` (starting at the
    ambient), and only then."""
    iso = hybrid_bicycle(PS)
    warm = hybrid_bicycle(PS.with_overrides({"plant.battery.thermal": True,
                                            "plant.battery.ambient_temperature": 300.0}))
    assert "battery temperature" not in [v.name for v in iso.states]
    names = [v.name for v in warm.states]
    assert len(names) == len(iso.states) + 1 and set(names) - {v.name for v in iso.states} == {"battery temperature"}
    x0 = warm.initial_state(warm.params)
    assert len(x0) == len(iso.initial_state(iso.params)) + 1
    assert float(x0[names.index("battery temperature")]) == 300.0

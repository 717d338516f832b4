"""The hybrid bicycle system (systems.hybrid_bicycle): energy closure, trajectory columns, distance-indexed
signals, the pedelec rules and the rating metrics (reference spec hybrid.md §4, §6, §7, §10)."""

from pathlib import Path

import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params, sim, systems
from h2loop.controllers.route import RouteSchedule
from h2loop.core import Scenario, SolverOptions
from h2loop.core.signal import Constant, Steps
from h2loop.io.route_file import read_route, reference_route
from h2loop.models import LinearPlant
from h2loop.systems import hybrid_bicycle as hy
from h2loop.systems.hybrid_metrics import Rating, _rating, metrics, rated_current

PS = params.load("hung2020_hybrid")
COLUMNS = ("time [s]", "distance [m]", "speed [m/s]", "grade [-]", "battery SOC [-]", "battery current [A]",
           "battery power [W]", "bus voltage [V]", "stack power [W]", "motor power [W]", "stack energy [J]",
           "battery energy [J]", "hydrogen used [mol]")


@pytest.fixture(scope="module")
def short_run():
    s = systems.build(PS.with_overrides({"plant.stack.cells": 25.0}))
    tr = sim.simulate(s.plant, s.controllers, Scenario(4.0, {}, solver=SolverOptions("rk4", 1e-3)))
    return s, s.postprocess(tr)


def test_energy_closure_and_columns(short_run):
    """Oracle: the energy closure of hybrid.md §7, exact pointwise by bus eq. (1):
    E_fc + E_bch = E_md + (1 − η_fc) E_fc + E_bl, residual ≤ 1e-9 (RK4); battery energy = E_bch − E_bl;
    the issue's trajectory columns by their exact labels."""
    s, tr = short_run
    for label in COLUMNS:
        assert label in tr.columns, label
    summ = s.summarize(tr)
    assert summ["energy balance residual [-]"] <= 1e-9
    assert summ["stack energy [J]"] > 300.0 and summ["motor energy [J]"] > 300.0
    np.testing.assert_allclose(tr["battery energy [J]"], tr["battery chemical energy [J]"] -
                               tr["battery loss energy [J]"], rtol=1e-12, atol=1e-9)
    # bus power balance at every logged sample: η_fc P_fc + P_b = V_bus I_md
    np.testing.assert_allclose(0.95 * tr["stack power [W]"] + tr["battery power [W]"], tr["motor power [W]"],
                               rtol=1e-12, atol=1e-9)


def test_route_by_distance_equals_time_steps_at_constant_speed():
    """Oracle: at constant speed v the distance-indexed grade G(x) equals the time staircase with switch times
    x_i / v (hybrid.md §6.1: the time rule of core/signal.py applied to distance)."""
    v = 2.5
    route = reference_route("hung2020_staircase")
    plant = LinearPlant([[0.0]], [[1.0]], states=[("distance", "m")], inputs=[("speed", "m/s")])
    rs = RouteSchedule(route.distance, route.grade, sample_time=0.5)
    times = list(route.distance[:-1] / v)
    time_grade = Steps(times, list(route.grade))
    scen = Scenario(500.0, {"speed": Constant(v)}, solver=SolverOptions("rk4", 0.5))
    tr = sim.simulate(plant, rs, scen)
    t = tr["time [s]"]
    inside = t < route.length / v - 1e-9
    expected = np.array([float(time_grade(ti)) for ti in t])
    np.testing.assert_array_equal(tr["grade [-]"][inside], expected[inside])
    assert np.all(tr["grade [-]"][~inside] == 0.0)  # past the last row: G = 0


def test_shipped_route_files_equal_the_reference_routes():
    """Oracle: hybrid.md §6.4 rows (the CSV files under scenarios/routes/ are the same numbers)."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "scenarios" / "routes"
    for name in ("hung2020_staircase", "hung2020_hills"):
        a, b = read_route(root / f"{name}.csv"), reference_route(name)
        np.testing.assert_array_equal(a.distance, b.distance)
        np.testing.assert_array_equal(a.elevation, b.elevation)
    assert reference_route("hung2020_hills", 4).length == 9120.0
    np.testing.assert_allclose(reference_route("hung2020_staircase").grade, [0.0, 0.017, 0.026], rtol=1e-12)


def test_design_binding_reaches_plant_and_energy_manager():
    """Oracle: the binding contract: one key, one value, in every tree that reads it (the stack's cells in the
    plant and in the energy manager's polarisation)."""
    s = systems.build(PS)
    pp, cps = s.values_for({"plant.stack.cells": 22.0, "controller.ems.ramp_up": 30.0})
    assert float(pp["stack"]["cells"]) == 22.0 and float(cps[1]["stack"]["cells"]) == 22.0
    assert float(cps[1]["ramp_up"]) == 30.0


def test_pedelec_taper_and_bus_current_limit():
    """Oracle: hybrid.md §4 by hand: the taper c(v) = (v_2 − v)/(v_2 − v_1) between 22 and 25 km/h, no assist
    from 25 km/h; at d_lim,bus the quasi-steady bus current d i_a/η_md equals I_lim."""
    s = systems.build(PS.with_overrides({"controller.pas.cutoff": True, "controller.speed_control": False}))
    pas = s.controllers[2]
    p = pas.params
    y = {"speed": 6.5, "crank angle": 0.0, "bus voltage": 38.0, "stack power": 300.0}
    state = (jnp.asarray(20.0), jnp.asarray(0.0))  # filtered torque high: full assist level
    out, _ = pas.step(0.0, y, {}, state, p)
    c = (6.9444 - 6.5) / (6.9444 - 6.1111)
    d_lim, d_bus = pas.limits(6.5, 38.0, 300.0, p)
    assert float(out["converter ratio"]) == pytest.approx(min(c * 1.0, float(d_lim), float(d_bus)), rel=1e-12)
    out, _ = pas.step(0.0, {**y, "speed": 7.0}, {}, state, p)
    assert float(out["converter ratio"]) == 0.0
    i_lim = min(30.0, 5 * 8.0 + 0.95 * 300.0 / 38.0)
    kw = 0.9 * 6.5 / 0.34
    i_a = (float(d_bus) * 38.0 - kw) / 0.5
    assert float(d_bus) * i_a / 0.95 == pytest.approx(i_lim, rel=1e-12)


def test_ratio_mode_current_target_by_hand():
    """Oracle: hybrid.md §4 ratio mode by hand: τ̄_n = τ̄_{n−1} + (T_s/τ_f)(τ_c − τ̄_{n−1}), s = min(τ̄/τ_on, 1),
    i* = c(v) s r_a τ̄/(γ K_b), d = (K_b ω + R_a i*)/V_bus below the limits, no PI (the integrator is unchanged);
    with the taper, c(v) scales the target, not the ratio."""
    s = systems.build(PS.with_overrides({"controller.pas.mode": "ratio", "controller.pas.cutoff": True}))
    pas = s.controllers[2]
    p = pas.params
    y = {"speed": 5.0, "crank angle": 0.3, "bus voltage": 38.0, "stack power": 200.0}
    state = (jnp.asarray(9.0), jnp.asarray(0.123))
    out, (tau, integ) = pas.step(0.0, y, {}, state, p)
    tau_ref = 9.0 + (0.01 / 0.5) * (0.175 * 125.0 * abs(np.cos(0.3)) - 9.0)
    i_star = min(tau_ref / 10.0, 1.0) * 2.0 * tau_ref / (4.0 * 0.9)
    assert float(tau) == pytest.approx(tau_ref, rel=1e-14) and float(integ) == 0.123
    assert float(out["converter ratio"]) == pytest.approx((0.9 * 5.0 / 0.34 + 0.5 * i_star) / 38.0, rel=1e-12)
    v = 6.5
    out, _ = pas.step(0.0, {**y, "speed": v}, {}, state, p)
    c = (6.9444 - v) / (6.9444 - 6.1111)
    assert float(out["converter ratio"]) == pytest.approx((0.9 * v / 0.34 + 0.5 * c * i_star) / 38.0, rel=1e-12)


def test_rating_metrics_by_hand():
    """Oracle: hand counts: 3 of 5 samples above 250 W → 0.03 s; whole-run mean flagged for a short run;
    θ_1 = (1 − e^{−T_s/τ_th}) (i/I_r)² after one sample."""
    cols = {"motor shaft power [W]": np.array([100.0, 260.0, 300.0, 251.0, 10.0]),
            "armature current [A]": np.array([13.713, 0.0, 0.0, 0.0, 0.0]),
            "converter ratio [-]": np.array([0.0, 0.5, 0.5, 0.0, 0.0]),
            "speed [m/s]": np.array([1.0, 2.0, 3.0, 4.0, 5.0])}
    out = _rating(cols, 0.01, Rating(), 13.713)
    assert out["time above rating [s]"] == pytest.approx(0.03)
    assert out["P_30 whole-run mean"] and out["P_30 [W]"] == pytest.approx(np.mean(cols["motor shaft power [W]"]))
    assert out["winding heating proxy max [-]"] == pytest.approx(1 - np.exp(-0.01 / 900.0), rel=1e-12)
    assert out["max assisted speed [m/s]"] == 3.0


def test_rating_keys_window_and_rated_current():
    """Oracle: hybrid.md §6.6/§12.6 by hand. I_r = (250 W/ω + B_1 ω)/K_b at ω = (25/3.6)/0.34 rad/s is 13.713 A
    (printed); a window of 3 samples over 5 gives the largest 3-sample mean (not flagged), one of 5 samples the
    whole-run mean (flagged); the rated power and time constant are the ``analysis.*`` keys of the set."""
    plant = hy.build(PS).plant
    assert rated_current(250.0, plant.params) == pytest.approx(13.713, abs=5e-4)
    rating = Rating.of(PS)
    assert rating == Rating(250.0, 1800.0, 900.0)
    p_sh = np.array([100.0, 260.0, 300.0, 251.0, 10.0])
    cols = {"motor shaft power [W]": p_sh, "armature current [A]": np.full(5, 2.0),
            "converter ratio [-]": np.zeros(5), "speed [m/s]": np.ones(5)}
    short = _rating(cols, 0.01, Rating(255.0, 0.03, 0.02), 4.0)
    assert short["time above rating [s]"] == pytest.approx(0.02) and not short["P_30 whole-run mean"]
    assert short["P_30 [W]"] == pytest.approx((260.0 + 300.0 + 251.0) / 3, rel=1e-12)
    a = np.exp(-0.01 / 0.02)
    theta = [0.0]
    for _ in range(4):
        theta.append(theta[-1] * a + (1 - a) * 0.25)
    assert short["winding heating proxy max [-]"] == pytest.approx(max(theta), rel=1e-12)
    assert short["continuous rating respected"]  # θ_max = 0.25 (1 − a⁴) ≤ 1
    hot = {**cols, "armature current [A]": np.full(5, 9.0)}  # (9/4)² = 5.06: θ_1 = 5.06 (1 − a) > 1
    assert not _rating(hot, 0.01, Rating(255.0, 0.03, 0.02), 4.0)["continuous rating respected"]
    assert _rating(cols, 0.01, Rating(255.0, 0.05, 0.02), 4.0)["P_30 whole-run mean"]


def test_flags_read_each_designs_limits():
    """Oracle: hybrid.md §12.7: C-rate, cell-voltage and soft-SOC flags against the design's own limits (the
    battery carries them), ``battery limit`` only for SOC outside [0, 1]; the isothermal run's highest battery
    temperature is ``plant.battery.temperature``."""
    plant = hy.build(PS).plant
    n = 11
    cols = {"time [s]": np.arange(n) * 0.01, "distance [m]": np.linspace(0, 10, n), "speed [m/s]": np.ones(n),
            "battery SOC [-]": np.linspace(0.7, 0.25, n), "battery current [A]": np.full(n, 45.0),
            "bus voltage [V]": np.full(n, 31.0), "stack power command [W]": np.zeros(n),
            "thermostat mode [-]": np.zeros(n), "motor shaft power [W]": np.zeros(n),
            "armature current [A]": np.zeros(n), "converter ratio [-]": np.zeros(n)}
    for k in ("hydrogen used [mol]", "stack energy [J]", "battery chemical energy [J]", "battery loss energy [J]",
              "motor energy [J]", "battery throughput [A h]"):
        cols[k] = np.zeros(n)
    out = metrics(cols, plant.params, 100.0, p_initial=0.0)
    assert out["c_rate_limit_exceeded"] and not out["cell_voltage_window_left"] and out["soc_soft_window_left"]
    assert not out["battery limit"] and out["max battery temperature [K]"] == 293.15
    loose = hy.build(PS.with_overrides({"plant.battery.max_discharge_rate": 6.0, "controller.ems.soc_min": 0.2,
                                        "plant.battery.min_cell_voltage": 3.2})).plant
    out = metrics(cols, loose.params, 100.0, p_initial=0.0)
    assert not out["c_rate_limit_exceeded"] and out["cell_voltage_window_left"] and not out["soc_soft_window_left"]


def test_thermal_run_closes_the_energy_balance_and_warms():
    """Oracle: the energy closure of hybrid.md §7 holds with the thermal state (≤ 1e-9, RK4); the pack, heated by
    its losses from T_amb, is warmer at the end and the metric is the column's maximum."""
    s = systems.build(PS.with_overrides({"plant.stack.cells": 20.0, "plant.battery.thermal": True,
                                         "plant.battery.heat_capacity": 1.0}))
    tr = s.postprocess(sim.simulate(s.plant, s.controllers, Scenario(4.0, {}, solver=SolverOptions("rk4", 1e-3))))
    temp = tr["battery temperature [K]"]
    summ = s.summarize(tr)
    assert temp[0] == 293.15 and temp[-1] > 293.15 + 1e-3
    assert summ["energy balance residual [-]"] <= 1e-9
    assert summ["max battery temperature [K]"] == float(temp.max())


def test_finish_tick_cuts_the_summary():
    """Oracle: hybrid.md §1: the run ends at the first tick with x_n ≥ L."""
    cols = {"distance [m]": np.array([0.0, 5.0, 10.0, 12.0]), "time [s]": np.arange(4.0)}
    cut = hy.finish(cols, 10.0)
    assert list(cut["time [s]"]) == [0.0, 1.0, 2.0]


def test_sweep_metrics_equal_single_runs(tmp_path):
    """Oracle: the System contract, a sweep's design i equals the run of design i alone (its own cells and
    capacity: C-rates, cycles and the ramp memory P_idle depend on them)."""
    from h2loop.io import load_scenario
    from h2loop.run import run_spec
    from h2loop.sweep import load_sweep, run_sweep
    from h2loop.sweep.dataset import load_results

    scen = tmp_path / "s.toml"
    scen.write_text('params = "hung2020_hybrid"\n[simulation]\nduration = 3.0\nsolver = "rk4"\nstep = 0.001\n')
    sweep = tmp_path / "w.toml"
    sweep.write_text('scenario = "s.toml"\nchunk_size = 2\n[vary."plant.stack.cells"]\nvalues = [20.0, 40.0]\n'
                     '[vary."plant.battery.capacity"]\nvalues = [4.0, 16.0]\n')
    run_sweep(load_sweep(sweep), tmp_path / "out", progress=False)
    df = load_results(tmp_path / "out").frame
    assert len(df) == 4 and (df["status"] == "ok").all()
    for _, row in df.iterrows():
        k, q = row["plant.stack.cells"], row["plant.battery.capacity"]
        _, _, summary = run_spec(load_scenario(scen, {"plant.stack.cells": k, "plant.battery.capacity": q}))
        for name in ("peak discharge C-rate [1/h]", "equivalent full cycles [-]", "max stack ramp [W/s]",
                     "hydrogen [g/km]", "energy balance residual [-]", "min bus voltage [V]"):
            assert row[f"metric:{name}"] == pytest.approx(float(summary["metrics"][name]), rel=1e-12,
                                                          abs=1e-15), (k, q, name)


R200 = Path(__file__).resolve().parents[1] / "scenarios" / "hybrid_bicycle_r200.toml"
R200_REFERENCE = {"armature current [A]": 9.522, "motor shaft power [W]": 138.7, "motor power [W]": 195.1,
                  "stack power [W]": 205.4}
"""hybrid.md §6.5 and §8.3: the R200 cycle at its 20 km/h equilibrium (stack = bus/η_fc, follower at z_ref)."""
R200_G_PER_KM = {20.0: 0.491, 30.0: 0.471, 40.0: 0.461}


def _quasi_static(ps, v, grade=0.0):
    """Steady state at speed v [m/s] by hand (hybrid.md §6.5, §8.1): motor force, i_a, U_a, bus and shaft power."""
    rw, kb, ra, b1 = (ps[k] for k in ("plant.bike.wheel_radius", "plant.motor.back_emf_constant",
                                      "plant.motor.resistance", "plant.motor.viscous_friction"))
    w = v / rw
    mass = ps["plant.bike.mass"] + ps["plant.rider.mass"]
    road = (0.5 * ps["plant.air.density"] * ps["plant.bike.drag_area"] * v * v
            + mass * ps["plant.constants.gravity"] * (ps["plant.bike.rolling_coefficient"] + grade))
    rider = 2 / np.pi * ps["plant.bike.crank_length"] * ps["plant.rider.pedal_force"] / (
        ps["plant.bike.gear_ratio"] * rw)
    i_a = ((road - rider) * rw + b1 * w) / kb
    u_a = kb * w + ra * i_a
    return {"road load [N]": road, "rider force [N]": rider, "armature current [A]": i_a,
            "motor shaft power [W]": (kb * i_a - b1 * w) * w, "motor power [W]": u_a * i_a /
            ps["plant.converter.efficiency"]}


def _stack_g_per_km(ps, cells, p_fc, v):
    """H2 [g/km] of the stack at power p_fc [W] and speed v: j from k A j V_cell(j) = P (§5 step 8), ṅ = k I/(2F)."""
    from h2loop.controllers.ems import bisect, stack_power_fn
    from h2loop.models import pem_stack
    from h2loop.models.hybrid import hybrid_bicycle

    sp = hybrid_bicycle(ps.with_overrides({"plant.stack.cells": cells})).params["stack"]
    j = bisect(stack_power_fn(pem_stack.cell_voltage_rhs, sp), p_fc, 0.0, 0.999 * sp["limiting_current_density"])
    return float(2.01588 * cells * sp["cell_area"] * j / (2 * sp["faraday"]) * 1000.0 / v)


def test_r200_and_pedelec_reference_figures_by_hand():
    """Oracle: the printed figures of hybrid.md §6.5 (R200: 60 rpm and 70 W rider at 20 km/h, road load 37.57 N =
    rider + motor force, i_a = 9.522 A, shaft 138.7 W, bus 195.1 W = 9.76 Wh/km, stack 205.4 W → 0.491 / 0.471 /
    0.461 g/km for k = 20 / 30 / 40) and §8.3 (pedelec R2 at 6 m/s: bus 45 / 184 / 274 W, shaft 38 / 136 / 188 W
    on 0 / 1.7 / 2.6 %) and the §8.1 demand table at 10.19 m/s (i_a, bus and shaft power on the five grades), from
    the shipped scenarios' parameters and the stack model; the ratio-mode current target
    r_a τ̄/(γ K_b) of §4 is the equilibrium current."""
    from h2loop.io import load_scenario

    ps = load_scenario(R200).params
    v = 20.0 / 3.6
    rw, gamma, kb, b1 = (ps[k] for k in ("plant.bike.wheel_radius", "plant.bike.gear_ratio",
                                         "plant.motor.back_emf_constant", "plant.motor.viscous_friction"))
    tau_bar = 2 / np.pi * ps["plant.bike.crank_length"] * ps["plant.rider.pedal_force"]
    assert ps["controller.pas.mode"] == "ratio" and ps["controller.pas.cutoff"]
    assert v / rw / gamma * 30 / np.pi == pytest.approx(60.0, abs=0.05)
    assert tau_bar * v / (rw * gamma) == pytest.approx(70.0, abs=0.05)
    i_a = ps["controller.pas.assist_ratio"] * tau_bar / (gamma * kb)  # the ratio-mode current target (§4)
    w = v / rw
    q = {"armature current [A]": i_a, "motor shaft power [W]": (kb * i_a - b1 * w) * w,
         "motor power [W]": (kb * w + ps["plant.motor.resistance"] * i_a) * i_a / ps["plant.converter.efficiency"]}
    q["stack power [W]"] = q["motor power [W]"] / ps["plant.fc_converter.efficiency"]
    road = _quasi_static(ps, v)
    assert road["road load [N]"] == pytest.approx(37.57, abs=5e-3)  # 20 km/h is the equilibrium:
    assert road["rider force [N]"] + q["motor shaft power [W]"] / v == pytest.approx(road["road load [N]"], abs=5e-3)
    for k, ref in R200_REFERENCE.items():
        assert q[k] == pytest.approx(ref, abs=0.05 if ref > 100 else 5e-4), k
    assert q["motor power [W]"] / v / 3.6 == pytest.approx(9.76, abs=5e-3)  # Wh/km
    for cells, ref in R200_G_PER_KM.items():
        assert _stack_g_per_km(ps, cells, 205.4, v) == pytest.approx(ref, abs=5e-4), cells
    pedelec = load_scenario(R200.with_name("hybrid_bicycle_pedelec.toml")).params
    for grade, bus, shaft in ((0.0, 45, 38), (0.017, 184, 136), (0.026, 274, 188)):
        q = _quasi_static(pedelec, pedelec["controller.speed_reference"], grade)
        assert round(q["motor power [W]"]) == bus and round(q["motor shaft power [W]"]) == shaft
        assert q["motor shaft power [W]"] < 250.0
    for grade, i_a, bus, shaft in ((0.0, 10.25, 346, 272), (0.017, 16.42, 608, 438), (0.026, 19.69, 763, 527),
                                   (-0.017, 4.07, 124, 105), (-0.026, 0.80, 23, 17)):  # §8.1 at 10.19 m/s
        q = _quasi_static(PS, 10.19, grade)
        assert round(q["armature current [A]"], 2) == i_a and round(q["motor power [W]"]) == bus
        assert round(q["motor shaft power [W]"]) == shaft


def _window_means(tr, lo, hi):
    t = tr["time [s]"]
    m = (t >= lo) & (t < hi)
    out = {k: float(np.mean(tr[k][m])) for k in ("speed [m/s]", *R200_REFERENCE)}
    i = np.nonzero(m)[0][[0, -1]]
    dx = float(np.diff(tr["distance [m]"][i])[0])
    out["hydrogen [g/km]"] = 2.01588 * float(np.diff(tr["hydrogen used [mol]"][i])[0]) * 1000.0 / dx
    out["motor energy [Wh/km]"] = float(np.diff(tr["motor energy [J]"][i])[0]) / 3.6 / dx
    return out


def test_r200_cycle_settles_at_the_reference_operating_point():
    """Oracle: hybrid.md §6.5/§8.3: the simulated R200 cycle (k = 30, ratio mode, follower) settles at 20 km/h
    and the quasi-static figures: means over [240, 300) s (240 crank turns, so the pedal ripple averages out)
    within 0.2 % (speed, i_a), 0.5 % (shaft and bus power) and 1 % (stack power, H2 0.471 g/km; the follower is
    still restoring the launch's charge)."""
    from h2loop.io import load_scenario
    from h2loop.run import run_spec

    tr = run_spec(load_scenario(R200, {"simulation.duration": 300.0}))[1]
    got = _window_means(tr, 240.0, 300.0)
    assert got["speed [m/s]"] == pytest.approx(20 / 3.6, rel=2e-3)
    assert got["armature current [A]"] == pytest.approx(9.522, rel=2e-3)
    assert got["motor shaft power [W]"] == pytest.approx(138.7, rel=5e-3)
    assert got["motor power [W]"] == pytest.approx(195.1, rel=5e-3)
    assert got["stack power [W]"] == pytest.approx(205.4, rel=1e-2)
    assert got["hydrogen [g/km]"] == pytest.approx(0.471, rel=1e-2)


@pytest.mark.slow
@pytest.mark.parametrize("cells", sorted(R200_G_PER_KM))
def test_r200_full_cycle(cells):
    """Oracle: hybrid.md §6.5/§8.3 on the whole 1800 s cycle: over its last 300 s H2 within 0.5 % of 0.491 /
    0.471 / 0.461 g/km (k = 20 / 30 / 40) and 9.76 Wh/km; §6.6: within the 250 W rating (no time above it, P_30 over
    a full 1800 s window below it, θ_max ≤ 1), no assist above 25 km/h; charge sustained (§7)."""
    from h2loop.io import load_scenario
    from h2loop.run import run_spec

    _, tr, summary = run_spec(load_scenario(R200, {"plant.stack.cells": cells}))
    got = _window_means(tr, 1500.0, 1800.0)
    assert got["hydrogen [g/km]"] == pytest.approx(R200_G_PER_KM[cells], rel=5e-3)
    assert got["motor energy [Wh/km]"] == pytest.approx(9.76, rel=5e-3)
    m = summary["metrics"]
    assert m["time above rating [s]"] == 0.0 and not m["P_30 whole-run mean"] and m["P_30 [W]"] < 250.0
    assert m["continuous rating respected"] and m["max assisted speed [m/s]"] <= 25 / 3.6
    assert m["charge sustained"] and not m["finished"] and m["energy balance residual [-]"] <= 1e-9


def test_the_set_is_hung2020_plus_the_hybrid_keys():
    """Oracle: hybrid.md §9: ``hung2020_hybrid`` = ``hung2020`` + the new keys: every hung2020 key with its value,
    unit and range, except ``controller.speed_control`` (true: hybrid.md §4, on a 36-42 V bus d_0 = 1 would
    over-assist); the new keys are the battery, stack converter, stack limits, bus controller, pedelec, route,
    energy manager and rating keys of §9."""
    base = params.load("hung2020")
    for key, p in base.parameters.items():
        q = PS.parameter(key)
        same = (q.value, q.unit, q.min, q.max) == (p.value, p.unit, p.min, p.max)
        assert same or (key == "controller.speed_control" and q.value is True), key
    new = set(PS.keys()) - set(base.keys())
    prefixes = ("plant.battery.", "plant.fc_converter.", "plant.stack.", "controller.pas.", "controller.ems.",
                "controller.route", "controller.bus_current_limit", "analysis.")
    assert all(k.startswith(prefixes) for k in new), sorted(new)
    for key in ("plant.battery.thermal", "plant.battery.ambient_temperature", "plant.battery.heat_capacity",
                "plant.battery.conductance", "analysis.rated_power", "analysis.rating_window",
                "analysis.thermal_time", "controller.pas.mode", "controller.ems.grid"):
        assert key in new, key

"""The energy managers (controllers.ems and its four strategies) against the reference decisions of hybrid.md §5,
hand-computed pipeline steps and a charge-sustaining closed loop."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop import params, systems
from h2loop.controllers.ems import stack_power_fn
from h2loop.models.battery import pack_values
from h2loop.models.dc_bus import bus_voltage

PS = params.load("hung2020_hybrid")


def _ems(kind, **over):
    s = systems.build(PS.with_overrides({"controller.ems.kind": kind, **over}))
    return s.controllers[1], s.plant.params["battery"]


def _meas(ems, bat, z, p_bar, i_b=0.0):
    """Measurements at SOC z with V_1 = 0 (E = U_oc,p) and the filtered demand set to p_bar."""
    q = pack_values(z, bat, np)
    v_bus = q["ocv"] - q["r0"] * i_b
    y = {"bus voltage": v_bus, "battery current": i_b, "battery series resistance": q["r0"], "drive current": 0.0,
         "battery SOC": z}
    m = ems.measure(y, ems.params, 0.0)
    return {**m, "p_bar": jnp.asarray(p_bar)}


def test_stack_limits():
    """Oracle: hybrid.md §3: j_max = 0.982827 A/cm² (V_cell = 0.6 V), P_max = 26.5363 k W, P_idle = 1.98408 k W."""
    for k in (20.0, 40.0):
        ems, bat = _ems("follower", **{"plant.stack.cells": k})
        m = _meas(ems, bat, 0.7, 0.0)
        assert float(m["j_max"]) == pytest.approx(0.982827, abs=5e-7)
        assert float(m["p_max"]) == pytest.approx(26.5363 * k, rel=2e-6)
        assert float(m["p_idle"]) == pytest.approx(1.98408 * k, rel=3e-6)


@pytest.mark.parametrize(("z", "p_bar", "i_ref", "p_ref"), [
    (0.7, 100.0, 14, 200.314), (0.7, 346.0, 24, 292.823), (0.7, 608.0, 35, 387.735), (0.7, 763.0, 42, 444.492),
    (0.6, 100.0, 41, 436.557), (0.6, 346.0, 66, 617.226), (0.6, 608.0, 73, 660.909), (0.6, 763.0, 78, 690.111),
    (0.8, 346.0, 0, 59.522)])
def test_ecms_reference_decisions(z, p_bar, i_ref, p_ref):
    """Oracle: hybrid.md §5 (d) reference (k = 30, Q_p = 8 Ah, V_1 = 0 so E = U_oc,p): grid index and P_raw."""
    ems, bat = _ems("ecms", **{"plant.stack.cells": 30.0})
    i, p_raw, s, _ = ems.strategy.choose(_meas(ems, bat, z, p_bar), ems.params)
    assert int(i) == i_ref and float(p_raw) == pytest.approx(p_ref, abs=5e-4)
    assert float(s) == pytest.approx(1.8 + 10 * (0.7 - z), rel=1e-12)


def test_ecms_loss_free_optimum():
    """Oracle: the closed form of §5 (d): with R0 → 0 the optimum satisfies V_cell + j dV_cell/dj = V_LHV/(s η_fc);
    s = 1.8 gives j = 0.2305 A/cm² (the grid point next to it wins)."""
    ems, bat = _ems("ecms", **{"plant.battery.r0_factor": 1e-6})
    m = _meas(ems, bat, 0.7, 400.0)
    i, _, _, _ = ems.strategy.choose(m, ems.params)
    j = 0.05 + int(i) * (float(m["j_max"]) - 0.05) / 100
    assert abs(j - 0.2305) <= 0.5 * (float(m["j_max"]) - 0.05) / 100 + 1e-4


@pytest.mark.parametrize(("d", "s", "f"), [
    (0.5, 0.7, 0.5), (0.0, 0.7, 0.083), (1.0, 0.7, 0.917), (1.0, 0.9, 0.75), (0.3, 0.6, 0.47109399023),
    (0.46, 0.7, 0.44992947814), (0.8, 0.75, 0.66441954839), (0.2, 0.9, 0.08582392027), (0.1, 0.5, 0.35483870968)])
def test_fuzzy_reference_surface(d, s, f):
    """Oracle: hybrid.md §5 (c) reference (D, S) → F of the shipped .fis (centroid on 1001 samples)."""
    ems, bat = _ems("fuzzy")
    m = _meas(ems, bat, s, d * 0.95 * 40 * 26.5363)
    m["p_bar"] = jnp.asarray(d * ems.params["fc_efficiency"] * float(m["p_max"]))
    p_raw, _, _ = ems.strategy.raw(m, ems.params, 0.0)
    assert float(p_raw) / float(m["p_max"]) == pytest.approx(f, abs=1e-10)


def test_thermostat_hysteresis_decisions():
    """Oracle: hand decisions of q_m (on at z ≤ 0.65, off at z ≥ 0.75, else held) and P_raw = q 0.6 P_max."""
    ems, bat = _ems("thermostat")
    q = 0.0
    for z, want in ((0.70, 0), (0.66, 0), (0.65, 1), (0.70, 1), (0.749, 1), (0.75, 0), (0.70, 0)):
        m = _meas(ems, bat, z, 0.0)
        p_raw, q, _ = ems.strategy.raw(m, ems.params, q)
        assert float(q) == want and float(p_raw) == pytest.approx(want * 0.6 * float(m["p_max"]), rel=1e-15)


def test_follower_gain_and_pipeline_steps():
    """Oracle: hand computation of §5 steps 2-8 for the follower at one tick: K_s = 3600·8·37.127/600 =
    1782.096 W per unit SOC; ramp ±5 W per tick from the memory; P_fc(j*) = P_m within the bisection width."""
    ems, bat = _ems("follower")
    p = ems.params
    m = _meas(ems, bat, 0.68, 300.0)
    p_raw, _, _ = ems.strategy.raw(m, p, 0.0)
    assert float(p_raw) == pytest.approx(300.0 / 0.95 + 1782.096 * 0.02, rel=1e-12)
    q = pack_values(0.68, bat, np)
    y = {"bus voltage": q["ocv"], "battery current": 0.0, "battery series resistance": q["r0"],
         "drive current": 200.0 / q["ocv"], "battery SOC": 0.68}
    limits = ems.init(p)[3]
    out, (p_bar, p_m, _, _) = ems.step(0.0, y, {}, (jnp.asarray(100.0), jnp.asarray(120.0), 0.0, limits), p)
    assert float(p_bar) == pytest.approx(100.0 + 0.05 * (200.0 - 100.0), rel=1e-12)
    assert float(p_m) == pytest.approx(125.0, rel=1e-12)  # raw 146.7 W, ramp-limited to +5 W
    j = float(out["stack current command"]) / p["stack"]["cell_area"]
    assert float(stack_power_fn(ems.cell_voltage, p["stack"])(j)) == pytest.approx(125.0, rel=1e-12)


def test_charge_protection_caps_the_stack():
    """Oracle: step 7 by hand: near full charge the cap (P_md + (E + R0 I_ch) I_ch)/η_fc with
    I_ch = (N_s·4.2 V − E)/R0 binds."""
    ems, bat = _ems("follower")
    p = ems.params
    z = 0.97
    q = pack_values(z, bat, np)
    y = {"bus voltage": q["ocv"], "battery current": 0.0, "battery series resistance": q["r0"],
         "drive current": 0.0, "battery SOC": 0.85}
    _, (_, p_m, _, _) = ems.step(0.0, y, {}, (jnp.asarray(0.0), jnp.asarray(800.0), 0.0, ems.init(p)[3]), p)
    i_ch = min(8.0, (42.0 - q["ocv"]) / q["r0"])
    assert float(p_m) == pytest.approx((q["ocv"] + q["r0"] * i_ch) * i_ch / 0.95, rel=1e-12)


@pytest.mark.parametrize("kind", ["follower", "fuzzy", "ecms"])
def test_charge_sustaining_over_a_cycle(kind):
    """Oracle: charge sustaining (hybrid.md §7: |ΔSOC| ≤ 0.01) of the EMS in closed loop with the battery's
    charge balance (E = U_oc,p(z), V_1 = 0, stack at the command, bus eq. (1)) over 12 repeats of a 200-s
    demand cycle 150/700/350 W."""
    ems, bat = _ems(kind)
    p = ems.params
    cycle = jnp.asarray(np.repeat([150.0, 700.0, 350.0], [600, 700, 700]).tolist() * 12)

    def tick(carry, p_md):
        z, state, p_fc = carry
        q = pack_values(z, bat)
        v = bus_voltage(q["ocv"], q["r0"], p_md / q["ocv"], 0.95 * p_fc)
        i_md = p_md / v
        i_b = (q["ocv"] - v) / q["r0"]
        y = {"bus voltage": v, "battery current": i_b, "battery series resistance": q["r0"], "drive current": i_md,
             "battery SOC": z}
        _, state = ems.step(0.0, y, {}, state, p)
        eta = jnp.where(i_b >= 0, 1.0, 0.995)
        return (z - eta * i_b * 0.1 / (3600 * q["capacity"]), state, state[1]), z

    _, zs = jax.jit(lambda c: jax.lax.scan(tick, c, cycle))((jnp.asarray(0.7), ems.init(p), 0.0))
    zs = np.asarray(zs)
    assert abs(zs[-2000] - zs[-1]) <= 1e-3  # settled: the last cycle returns to where it started
    # the follower regulates to z_ref; ECMS's proportional correction settles where s(z) balances the mean
    # demand (0.689 here); the fuzzy rules have no reference: F(D, S) P_max η_fc meets the demand at S ≈ 0.717
    assert abs(zs[-1] - 0.7) <= {"follower": 0.01, "ecms": 0.02, "fuzzy": 0.03}[kind]

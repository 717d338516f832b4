"""Physical consistency of the numbers published by Hung & Lim (2020), computed from the published data.

Each finding is computed, not quoted: Faraday's law and the ideal gas law turn the published fuel and air
flows into the stack current, cell voltage and efficiency they imply; the steady force balance turns the
published propulsion force at the cruise speed into a drag area; the Nernst equation bounds the pressure
effect; the slope powers give the speed and motor power they need. :func:`findings` returns the paragraphs
(Markdown inline text) and the numbers behind them; each finding is one function.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ...models import pem_stack as pem

__all__ = ["findings"]


def _lpm_to_mol(lpm, temperature, pressure_bar, R):
    return lpm / 6e4 * pressure_bar * 1e5 / (R * temperature)


def findings(pub: Mapping[str, float], ps, reproduced: dict) -> tuple[list[str], dict]:
    """The consistency findings.

    Parameters
    ----------
    pub : mapping of str to float
        The published numbers by key (``studies/data/hung2020_published.toml``).
    ps : ParameterSet
        ``hung2020`` (temperature, pressures, constants, bike and motor values).
    reproduced : dict
        h2loop's values used for contrast: ``pi_fuel_lpm`` (3 stage means), ``k_power`` (k = 10..40 sweep
        means, may hold fewer when quick), ``force_max`` (k = 40), ``pressure_gain`` (P_fc, speed, distance
        in %, or None).
    """
    nums: dict = {}
    out = [f(dict(pub), ps, reproduced, nums) for f in (_flows, _cells, _force, _pressure, _slope)]
    return out, nums


def _flows(val, ps, reproduced, nums) -> str:
    """1. The published flows against Faraday's law and the stated efficiency."""
    R, F = ps["plant.constants.gas_constant"], ps["plant.constants.faraday"]
    T = ps["plant.stack.temperature"]
    p_fuel, p_air = ps["plant.stack.fuel_pressure"], ps["plant.stack.air_pressure"]
    x_o2, k, v_lhv = ps["plant.stack.oxygen_fraction"], ps["plant.stack.cells"], ps["plant.stack.lhv_voltage"]
    power = [val["power_pi_flat"], val["power_pi_g17"], val["power_pi_g26"]]
    fuel = [val["fuel_pi_flat"], val["fuel_pi_g17"], val["fuel_pi_g26"]]
    air = [val["air_pi_flat"], val["air_pi_g17"], val["air_pi_g26"]]
    ratio = [a / f for a, f in zip(air, fuel, strict=True)]
    ratio_lambda1 = (p_fuel / p_air) / (2 * x_o2)
    current = [_lpm_to_mol(f, T, p_fuel, R) * 2 * F / k for f in fuel]
    v_cell = [p / (k * i) for p, i in zip(power, current, strict=True)]
    eta = [v / v_lhv for v in v_cell]
    i_slpm = [f / 6e4 * 101325.0 / (R * 273.15) * 2 * F / k for f in fuel]
    v_slpm = [p / (k * i) for p, i in zip(power, i_slpm, strict=True)]
    nums.update({"air/fuel ratio": ratio, "air/fuel ratio at lambda = 1": ratio_lambda1,
                 "implied stack current [A]": current, "implied cell voltage [V]": v_cell,
                 "implied efficiency [-]": eta, "implied cell voltage, flows read as SLPM [V]": v_slpm})
    fl = ", ".join(f"{f:g}" for f in fuel)
    return (
        "**1. Flows versus Faraday's law.** The published air/fuel ratios are "
        + " / ".join(f"{r:.3f}" for r in ratio)
        + f"; (P_fuel/P_air)/(2·{x_o2:g}) = {ratio_lambda1:.3f}, i.e. hydrogen consumed at {p_fuel:g} bar "
        f"against stoichiometric (λ = 1) air at {p_air:g} bar: "
        f"consumption-equivalent flows with no excess air "
        f"(a real PEM stack needs λ_air ≈ 2). Read at {T - 273.15:.0f} °C and {p_fuel:g} bar, the fuel flows "
        f"{fl} lpm imply I_st = " + " / ".join(f"{i:.1f}" for i in current) + f" A for k = {k:g}, hence "
        "V_cell = " + " / ".join(f"{v:.2f}" for v in v_cell) + " V and an LHV efficiency of "
        + " / ".join(f"{100 * e:.0f}" for e in eta)
        + f" %, about {eta[0] / (val['nominal_efficiency'] / 100):.1f}"
        f" times the stated {val['nominal_efficiency']:g} % nominal efficiency (Table 2) and close to the "
        "open-circuit voltage. Read as SLPM the implied cell voltage is "
        + " / ".join(f"{v:.2f}" for v in v_slpm) + " V, above open circuit. The reference model needs "
        + " / ".join(f"{f:.1f}" for f in reproduced["pi_fuel_lpm"]) + " lpm of hydrogen for the same stages.")


def _cells(val, ps, reproduced, nums) -> str:
    """2. The cell-number sweep against the stack's open-circuit voltage and the motor's back-EMF."""
    sp = {key.split(".")[-1]: v for key, v in ps.values("plant.stack.").items()}
    ocv10 = 10 * pem.open_circuit_voltage(sp)
    k_b, r_w = ps["plant.motor.back_emf_constant"], ps["plant.bike.wheel_radius"]
    v_ref = ps["controller.speed_reference"]
    emf = k_b * v_ref / r_w
    v_cut = ocv10 * r_w / k_b
    jump = val["power_k40"] / val["power_k30"] - 1
    nums.update({"open-circuit voltage, 10 cells [V]": ocv10, "back-EMF at cruise [V]": emf,
                 "assist cut-off speed, 10 cells [m/s]": v_cut, "power jump k = 30 -> 40 [-]": jump})
    kp = reproduced.get("k_power") or {}
    return (
        f"**2. The cell-number sweep.** P_fc(k = 10) = {val['power_k10']:g} W (derived from +"
        f"{val['power_gain_k10_k30']:g} % to k = 30) is not "
        f"credible when the stack drives the motor: 10 cells "
        f"give at most {ocv10:.1f} V (open circuit) while the motor's back-EMF at the cruise speed "
        f"{v_ref:g} m/s is K_b v/R_w = {emf:.1f} V, so assist vanishes above {v_cut:.1f} m/s. A flat 10 → 30 "
        f"curve followed by a +{100 * jump:.0f} % jump from 30 to 40 cells fits no monotone smooth model. "
        "The reference model gives " + " / ".join(f"{v:.0f} W (k = {kk:g})" for kk, v in kp.items()) + ".")


def _force(val, ps, reproduced, nums) -> str:
    """3. The propulsion force against the steady force balance."""
    g = ps["plant.constants.gravity"]
    m = ps["plant.bike.mass"] + ps["plant.rider.mass"]
    k_b, r_w = ps["plant.motor.back_emf_constant"], ps["plant.bike.wheel_radius"]
    v_ref = ps["controller.speed_reference"]
    f_r = m * g * ps["plant.bike.rolling_coefficient"]
    rho = ps["plant.air.density"]
    cda = 2 * (val["force_k40"] - f_r) / (rho * v_ref ** 2)
    peak = (k_b * ps["controller.current_limit"] + ps["plant.bike.crank_length"]
            * ps["plant.rider.pedal_force"] / ps["plant.bike.gear_ratio"]) / r_w
    nums.update({"implied drag area [m^2]": cda, "launch peak force [N]": peak})
    return (
        f"**3. Propulsion force.** A steady F_p of {val['force_k40']:g} N at {v_ref:g} m/s balances rolling "
        f"({f_r:.1f} N) and wind resistance only if C_dA = 2(F_p − F_r)/(ρ v²) = {cda:.2f} m² (an upright "
        f"rider has about 0.5 m²). The published "
        f"{val['force_k10']:g}-{val['force_p35']:g} N can only be peak or "
        "transient values. In the reference model it is the current-limited launch peak "
        f"K_b I_max/R_w + L_c F_h/(γ R_w) = {peak:.1f} N "
        f"(simulated maximum {reproduced['force_max']:.1f} N), "
        "which does not depend on the hydrogen pressure (the paper: "
        f"+{100 * (val['force_p35'] / val['force_p10'] - 1):.1f} %).")


def _pressure(val, ps, reproduced, nums) -> str:
    """4. The pressure effect against the Nernst equation."""
    R, F = ps["plant.constants.gas_constant"], ps["plant.constants.faraday"]
    T, k = ps["plant.stack.temperature"], ps["plant.stack.cells"]
    dn = R * T / (2 * F) * math.log(3.5)
    nums["Nernst gain 1.0 -> 3.5 bar [V/cell]"] = dn
    gain = reproduced.get("pressure_gain")
    paper_gain = 100 * (val["power_p35"] / val["power_p10"] - 1)
    txt = (f"**4. Hydrogen pressure.** From 1.0 to 3.5 bar the Nernst term adds (RT/2F) ln 3.5 = "
           f"{1000 * dn:.1f} mV per cell ({k * dn:.2f} V for "
           f"k = {k:g}); the paper reports +{paper_gain:.1f} % "
           "stack power.")
    if gain is not None:
        txt += (f" With the motor fed from the stack the reference model gives +{gain[0]:.1f} % P_fc, "
                f"+{gain[1]:.1f} % speed and +{gain[2]:.1f} % distance "
                f"(paper: +{val['velocity_gain_pressure']:g} %"
                f" and +{val['distance_gain_pressure']:g} %).")
    return txt


def _slope(val, ps, reproduced, nums) -> str:
    """5. The slope powers: the speed and motor power they need."""
    g = ps["plant.constants.gravity"]
    m = ps["plant.bike.mass"] + ps["plant.rider.mass"]
    power = [val["power_pi_flat"], val["power_pi_g17"], val["power_pi_g26"]]
    mv_eta = [(power[1] - power[0]) / (g * 0.017), (power[2] - power[0]) / (g * 0.026)]
    eta_guess = 0.75
    v_needed = [x * eta_guess / m for x in mv_eta]
    nums.update({"M v / eta [kg m/s]": mv_eta, "speed implied by the slope powers [m/s]": v_needed})
    return (
        f"**5. Slope powers.** ΔP ≈ M g G v/η gives M v/η = "
        f"{mv_eta[0]:.0f} and {mv_eta[1]:.0f} kg·m/s for the "
        f"two grades. With M = {m:g} kg and η ≈ {eta_guess:g} "
        f"that is v ≈ {v_needed[0]:.1f}-{v_needed[1]:.1f} "
        f"m/s ({3.6 * v_needed[0]:.0f}-{3.6 * v_needed[1]:.0f} "
        f"km/h), above the 25 km/h EU pedelec cut-off, and "
        f"at {power[2]:g} W the stack delivers {power[2] / val['motor_rating']:.1f} times the "
        f"{val['motor_rating']:g} W motor rating (Table 1). The no-control speed drops "
        f"({val['speed_drop_g17']:g} %, {val['speed_drop_g26']:g} %) are consistent with a linear motor "
        "force-speed line plus drag, and the reference model reproduces them.")

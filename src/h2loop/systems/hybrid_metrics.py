"""Summary metrics of a hybrid-bicycle run (reference spec hybrid.md §6.6 and §7), from the logged samples.

Over the ticks ``n = 0..n_f`` (``n_f`` the finish tick, else the last):

- hydrogen ``m_H2 = 2.01588 g/mol n_H2`` and g/km; SOC-corrected (Zheng, Oh, Park & Cha 2012, IJHE 37, 1790)
  ``n_corr = n_H2 + E_bch/(2F V_LHV η̄_st η_fc)``, ``η̄_st = E_fc/(2F V_LHV n_H2)`` (NaN, undefined, when the
  stack delivered less than 1 J: no mean efficiency to price the battery's energy with);
- charge sustaining ``ΔSOC = z_f − z_0`` (sustained if ``|ΔSOC| ≤ 0.01``);
- stack ramp statistics on EMS ticks ``r_m = (P_m − P_{m−1})/T_e``: max, RMS, 95th percentile of ``|r|``, share at
  the limit (``|r| ≥ R (1 − 1e-9)``); thermostat switchings;
- battery throughput, equivalent full cycles, peak C-rates, bus-voltage extremes;
- energy closure ``E_fc + E_bch = E_md + (1 − η_fc) E_fc + E_bl``, its residual relative to
  ``max(E_fc + |E_bch|, 1 J)``;
- rating (Reg. (EU) 168/2013: 250 W continuous) on the shaft power ``P_sh``: time above the rating, the largest
  1800-s moving mean ``P_30`` (whole-run mean, flagged, for shorter runs), the winding-heating proxy
  ``θ_{n+1} = θ_n e^{−T_s/τ_th} + (1 − e^{−T_s/τ_th})(i_a⁺/I_r)²`` (the continuous rating respected if
  ``θ_max ≤ 1``) and the highest assisted speed;
- flags: ``battery limit`` (SOC outside [0, 1]), C-rate and cell-voltage excursions, soft SOC window left,
  against each design's own limits (``plant.battery.max_discharge_rate``, ``max_charge_rate``,
  ``min_cell_voltage``, ``max_cell_voltage``, ``controller.ems.soc_min``, ``soc_max``; hybrid.md §12.7);
- the highest battery temperature (the ``battery temperature [K]`` column when thermal, else the isothermal
  ``plant.battery.temperature``).

The rating numbers are the keys ``analysis.rated_power``, ``analysis.rating_window`` and ``analysis.thermal_time``
(:class:`Rating`); the rated current ``I_r`` is that of the rated power at 25 km/h plus the motor's friction,
``I_r = (P_r/ω_25 + B_1 ω_25)/K_b``, ``ω_25 = (25/3.6 m/s)/R_w`` (13.713 A for hung2020's motor, §6.6).
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["metrics", "Rating", "rated_current", "H2_MOLAR_MASS", "RATED_POWER", "RATING_WINDOW", "THERMAL_TIME",
           "RATED_CURRENT"]

H2_MOLAR_MASS = 2.01588
"""[g/mol]."""
RATED_POWER, RATING_WINDOW, THERMAL_TIME, RATED_CURRENT = 250.0, 1800.0, 900.0, 13.713
"""Continuous rating [W] and its window [s] (Reg. (EU) 168/2013; UNECE R85), winding time constant [s] and the
current of 250 W at 25 km/h plus friction [A] (hybrid.md §6.6, §9): the defaults of :class:`Rating`."""

PEDELEC_SPEED = 25.0 / 3.6
"""[m/s]: the speed of the rated current (Reg. (EU) 168/2013 Art. 2(2)(h): 25 km/h)."""


@dataclasses.dataclass(frozen=True)
class Rating:
    """The rating check's numbers: ``analysis.rated_power`` P_r [W], ``analysis.rating_window`` [s],
    ``analysis.thermal_time`` τ_th [s]."""

    rated_power: float = RATED_POWER
    window: float = RATING_WINDOW
    thermal_time: float = THERMAL_TIME

    @classmethod
    def of(cls, params) -> Rating:
        """From a parameter set with the ``analysis.*`` keys."""
        return cls(float(params["analysis.rated_power"]), float(params["analysis.rating_window"]),
                   float(params["analysis.thermal_time"]))


def rated_current(rated_power, plant_params) -> float:
    """``I_r = (P_r/ω_25 + B_1 ω_25)/K_b`` [A] with ``ω_25 = PEDELEC_SPEED/R_w`` and the design's motor."""
    motor = plant_params["motor"]
    omega = PEDELEC_SPEED / float(plant_params["bike"]["bike"]["wheel_radius"])
    return (rated_power / omega + float(motor["viscous_friction"]) * omega) / float(motor["back_emf_constant"])


def _ramps(cols, ts, te, p_initial, limit):
    t = np.asarray(cols["time [s]"])
    stride = int(round(te / ts))
    n = np.rint(t / ts).astype(int)
    p_m = np.asarray(cols["stack power command [W]"])[n % stride == 0]
    r = np.diff(np.concatenate([[p_initial], p_m])) / te
    a = np.abs(r)
    out = {"max stack ramp [W/s]": a.max(), "RMS stack ramp [W/s]": np.sqrt(np.mean(r * r)),
           "p95 stack ramp [W/s]": np.percentile(a, 95), "share of EMS ticks at the ramp limit [-]":
           np.mean(a >= limit * (1 - 1e-9))}
    q = np.asarray(cols["thermostat mode [-]"])[n % stride == 0]
    out["thermostat switchings [-]"] = float(np.count_nonzero(np.diff(np.concatenate([[0.0], q]))))
    return out


def _rating(cols, ts, rating: Rating, i_rated: float):
    p_sh = np.asarray(cols["motor shaft power [W]"])
    w = int(round(rating.window / ts))
    out = {"time above rating [s]": ts * np.count_nonzero(p_sh > rating.rated_power)}
    if p_sh.size > w:
        c = np.concatenate([[0.0], np.cumsum(p_sh)])
        out["P_30 [W]"] = np.max(c[w:] - c[:-w]) / w
        out["P_30 whole-run mean"] = False
    else:
        out["P_30 [W]"], out["P_30 whole-run mean"] = float(np.mean(p_sh)), True
    a = np.exp(-ts / rating.thermal_time)
    load = (np.maximum(np.asarray(cols["armature current [A]"]), 0.0) / i_rated) ** 2
    theta, th_max = 0.0, 0.0
    for v in load[:-1]:  # θ_{n+1} from sample n (a short loop: runs are at most 1.8e5 ticks)
        theta = theta * a + (1 - a) * v
        th_max = max(th_max, theta)
    out["winding heating proxy max [-]"] = th_max
    out["continuous rating respected"] = bool(th_max <= 1.0)
    d = np.asarray(cols["converter ratio [-]"])
    v = np.asarray(cols["speed [m/s]"])
    out["max assisted speed [m/s]"] = float(v[d > 0].max()) if np.any(d > 0) else 0.0
    return out


def metrics(cols, plant_params, length, *, ts=0.01, te=0.1, p_initial=None, ramp_limit=50.0, v_ref=10.19,
            rating: Rating = Rating()) -> dict:
    """The metrics of the module docstring from one run's columns (cut at the finish tick).

    ``plant_params`` is the run's composite params (battery layout and limits, converter efficiency, stack
    ``lhv_voltage`` and ``faraday``, motor and wheel); ``p_initial`` the ramp memory ``P_{−1}`` [W] (default: the
    energy manager's logged ``ramp start power [W]``); ``ramp_limit`` [W/s]; ``v_ref`` [m/s]; ``rating`` the
    ``analysis.*`` numbers.
    """
    if p_initial is None:
        p_initial = float(np.asarray(cols["ramp start power [W]"])[0])
    bat, sp = plant_params["battery"], plant_params["stack"]
    eta_fc = float(plant_params["fcc"]["efficiency"])
    q_p = float(bat["parallel"] * bat["capacity"])
    fin = {k: float(np.asarray(v)[-1]) for k, v in cols.items()}
    x_f, n_h2, e_fc = fin["distance [m]"], fin["hydrogen used [mol]"], fin["stack energy [J]"]
    e_bch, e_bl, e_md = fin["battery chemical energy [J]"], fin["battery loss energy [J]"], fin["motor energy [J]"]
    out = {"finished": bool(x_f >= length), "finish time [s]": fin["time [s]"], "final distance [m]": x_f}
    m_h2 = H2_MOLAR_MASS * n_h2
    out["hydrogen [g]"], out["hydrogen [g/km]"] = m_h2, 1000.0 * m_h2 / max(x_f, 1e-9)
    two_f_v = 2.0 * float(sp["faraday"]) * float(sp["lhv_voltage"])
    ran = e_fc >= 1.0 and n_h2 > 0  # a stack that never ran (thermostat off all ride) has no η̄_st
    eta_st = e_fc / (two_f_v * n_h2) if ran else 0.0
    n_corr = n_h2 + e_bch / (two_f_v * eta_st * eta_fc) if ran else float("nan")
    out["stack mean efficiency [-]"] = eta_st
    out["SOC-corrected hydrogen [g/km]"] = 1000.0 * H2_MOLAR_MASS * n_corr / max(x_f, 1e-9)
    z = np.asarray(cols["battery SOC [-]"])
    out["SOC change [-]"] = float(z[-1] - z[0])
    out["charge sustained"] = bool(abs(z[-1] - z[0]) <= 0.01)
    lhs = e_fc + e_bch
    out["energy balance residual [-]"] = abs(lhs - e_md - (1 - eta_fc) * e_fc - e_bl) / max(e_fc + abs(e_bch), 1.0)
    for k, v in (("stack energy [J]", e_fc), ("battery chemical energy [J]", e_bch),
                 ("battery loss energy [J]", e_bl), ("motor energy [J]", e_md)):
        out[k] = v
    i_b = np.asarray(cols["battery current [A]"])
    v_bus = np.asarray(cols["bus voltage [V]"])
    out["battery throughput [A h]"] = fin["battery throughput [A h]"]
    out["equivalent full cycles [-]"] = fin["battery throughput [A h]"] / (2 * q_p)
    out["peak discharge C-rate [1/h]"] = max(float(i_b.max()), 0.0) / q_p
    out["peak charge C-rate [1/h]"] = max(float(-i_b.min()), 0.0) / q_p
    out["min bus voltage [V]"], out["max bus voltage [V]"] = float(v_bus.min()), float(v_bus.max())
    out.update(_ramps(cols, ts, te, p_initial, ramp_limit))
    temp = cols.get("battery temperature [K]")
    out["max battery temperature [K]"] = float(np.max(temp)) if temp is not None else float(bat["temperature"])
    out.update(_rating(cols, ts, rating, rated_current(rating.rated_power, plant_params)))
    ns = float(bat["series"])
    out["battery limit"] = bool(z.min() < 0.0 or z.max() > 1.0)
    out["c_rate_limit_exceeded"] = bool(out["peak discharge C-rate [1/h]"] > float(bat["max_discharge_rate"])
                                        or out["peak charge C-rate [1/h]"] > float(bat["max_charge_rate"]))
    out["cell_voltage_window_left"] = bool(v_bus.min() / ns < float(bat["min_cell_voltage"])
                                           or v_bus.max() / ns > float(bat["max_cell_voltage"]))
    out["soc_soft_window_left"] = bool(z.min() < float(bat["soc_min"]) or z.max() > float(bat["soc_max"]))
    x = np.asarray(cols["distance [m]"])
    v = np.asarray(cols["speed [m/s]"])
    far = x >= 200.0
    out["min speed after 200 m [m/s]"] = float(v[far].min()) if np.any(far) else float("nan")
    out["ride feasible"] = bool(np.any(far) and v[far].min() >= 0.97 * v_ref and not out["battery limit"])
    return out

"""The rows of the hung2020 comparison: each published number next to the same metric of h2loop's runs.

:func:`comparison_rows` maps every entry of ``studies/data/hung2020_published.toml`` to a metric of the
runs of :func:`h2loop.studies.hung2020.run_all`; :func:`reference_rows` checks the two reference cases of the
specification's section 6 (full-length runs only).
"""

from __future__ import annotations

from ..models import pem_stack as pem
from .comparison import Row

__all__ = ["comparison_rows", "reference_rows", "REFERENCE", "CAUSES", "CAUSE_OF"]

CAUSES = {
    "pedal force": "the paper does not say how the pedal force changes with the rider's mass (h2loop assumes "
                   "F_h = 125 N · M_r / 75 kg, tag C)",
    "nernst": "pressure acts on this model through the Nernst term only (physical-consistency finding 4)",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`)."""
CAUSE_OF = {
    "rider_mass_distance_gain": "pedal force", "rider_mass_velocity_gain": "pedal force",
    "power_k10": "inconsistent", "power_k30": "inconsistent", "power_gain_k10_k30": "inconsistent",
    "distance_gain_k30_k40": "inconsistent", "velocity_gain_k30_k40": "inconsistent",
    "distance_gain_pressure": "nernst", "velocity_gain_pressure": "nernst", "power_p35": "nernst",
    **{f"{q}_pi_{s}": "inconsistent" for q in ("air", "fuel") for s in ("flat", "g17", "g26")},
}
"""Why a published number is not reproduced, by its key: the findings of :mod:`.hung2020_consistency` (1: the
flows contradict the stated efficiency; 2: the cell-number sweep fits no monotone model), and the causes above."""

REFERENCE = {
    "k = 40, 1.5 bar, flat, no PI": {
        "final distance [m]": 1123.60022801, "final speed [m/s]": 10.1890791548,
        "final stack energy [J]": 45238.5702491, "final hydrogen used [mol]": 0.296194785588,
        "max speed [m/s]": 10.1941242, "max propulsion force [N]": 74.1194851,
        "mean stack power flat [W]": 353.060391, "mean stack power grade 1.7 % [W]": 346.101593,
        "mean stack power grade 2.6 % [W]": 346.088602, "mean stack power sweep [W]": 346.089215},
    "k = 40, 1.5 bar, slope staircase + PI": {
        "final distance [m]": 1132.73511900, "final speed [m/s]": 10.1929231006,
        "final stack energy [J]": 73708.1800519, "final hydrogen used [mol]": 0.524564871117,
        "max speed [m/s]": 10.2927622, "max propulsion force [N]": 74.1200640,
        "mean stack power flat [W]": 346.183706, "mean stack power grade 1.7 % [W]": 608.060649,
        "mean stack power grade 2.6 % [W]": 763.014340, "mean stack power sweep [W]": 763.015915},
}
"""Spec section 6: an independent implementation (RK4 at 1 ms, CODATA R and F)."""
_FLOORS = {"[m]": 1.0, "[m/s]": 0.1, "[J]": 1.0, "[mol]": 1e-6, "[W]": 1.0, "[N]": 1.0}


def _gain(a, b):
    """``100 (b/a − 1)`` [%], or None when ``a`` is 0 (e.g. no stack power at k = 10)."""
    if a is None or b is None or float(a) == 0.0:
        return None
    return 100.0 * (float(b) / float(a) - 1.0)


def comparison_rows(runs, pub, ps, setup) -> list[Row]:
    """One :class:`Row` per published number (see the module docstring)."""
    rider, cells, pres, slope = (runs[k][2] for k in ("rider", "cells", "pressure", "slope"))
    ks, ps_ = setup.cells, setup.pressures

    def at_k(key, k):
        return float(cells[key][ks.index(k)]) if k in ks else None

    def at_p(key, p):
        return float(pres[key][ps_.index(p)]) if p in ps_ else None

    def stage(key, w, i):
        return float(slope[f"{key} {w} [{'W' if 'power' in key else 'lpm'}]"][i])

    P = "mean stack power sweep [W]"
    F = "max propulsion force [N]"
    X, V = "final distance [m]", "max speed [m/s]"
    both = lambda a, b: a is not None and b is not None  # noqa: E731
    val = {}
    val["rider_mass_distance_gain"] = _gain(rider[X][0], rider[X][-1])
    val["rider_mass_velocity_gain"] = _gain(rider[V][0], rider[V][-1])
    for k in (10, 30, 40):
        val[f"power_k{k}"] = at_k(P, float(k))
        if k != 30:
            val[f"force_k{k}"] = at_k(F, float(k))
    if both(at_k(P, 10.0), at_k(P, 30.0)):
        val["power_gain_k10_k30"] = _gain(at_k(P, 10.0), at_k(P, 30.0))
    if both(at_k(X, 30.0), at_k(X, 40.0)):
        val["distance_gain_k30_k40"] = _gain(at_k(X, 30.0), at_k(X, 40.0))
        val["velocity_gain_k30_k40"] = _gain(at_k(V, 30.0), at_k(V, 40.0))
    val["power_p10"], val["power_p35"] = at_p(P, 1.0), at_p(P, 3.5)
    val["force_p10"], val["force_p35"] = at_p(F, 1.0), at_p(F, 3.5)
    val["distance_gain_pressure"] = _gain(at_p(X, 1.0), at_p(X, 3.5))
    val["velocity_gain_pressure"] = _gain(at_p(V, 1.0), at_p(V, 3.5))
    val["speed_drop_g17"] = 100.0 * float(slope["speed drop grade 1.7 % [-]"][0])
    val["speed_drop_g26"] = 100.0 * float(slope["speed drop grade 2.6 % [-]"][0])
    for tag, w in (("flat", "flat"), ("g17", "grade 1.7 %"), ("g26", "grade 2.6 %")):
        val[f"power_pi_{tag}"] = stage("mean stack power", w, 1)
        val[f"air_pi_{tag}"] = stage("mean air flow", w, 1)
        val[f"fuel_pi_{tag}"] = stage("mean hydrogen flow", w, 1)
    sp = {k.split(".")[-1]: v for k, v in ps.values("plant.stack.").items()}
    val["nominal_efficiency"] = 100.0 * float(pem.efficiency(pem.cell_voltage(0.978, sp), sp))
    notes = {
        "power_k10": "diode regime: 10 cells cannot drive the motor above ~3.7 m/s (consistency 2)",
        "power_k30": "", "power_gain_k10_k30": "undefined when P_fc(k = 10) = 0",
        "force_k10": "launch peak limited by the stack voltage of 10 cells",
        "force_k40": "current-limited launch peak (consistency 3)",
        "power_p10": "window mean [110, 120) s", "power_p35": "Nernst term only: +5.6 % (consistency 4)",
        "speed_drop_g17": "calibration target (docs/studies/hung2020.md §2)", "speed_drop_g26": "calibration target",
        "power_pi_g17": "calibration target (docs/studies/hung2020.md §2)", "power_pi_g26": "calibration target",
        "air_pi_flat": "lpm at 55 °C, 1.0 bar, λ = 1 (consistency 1)",
        "fuel_pi_flat": "lpm at 55 °C, 1.5 bar (consistency 1)",
        "nominal_efficiency": "V_cell / 1.253 V at 0.978 A/cm²: defines the nominal point (A_cell, tag C)",
        "rider_mass_distance_gain": "F_h = 125 N · M_r / 75 kg (tag C)",
        "rider_mass_velocity_gain": "F_h = 125 N · M_r / 75 kg (tag C)",
    }
    rows = []
    for key, entry in pub.items():
        if key not in val and key != "motor_rating":
            continue
        if key == "motor_rating":
            continue  # a rating, compared in the consistency section
        note = notes.get(key, "") or entry.get("note", "")
        rows.append(Row(entry["quantity"], entry["unit"], float(entry["value"]), val[key], entry["source"],
                        note, CAUSE_OF.get(key, "")))
    return rows


def reference_rows(runs, setup) -> list[tuple]:
    """``(case, quantity, reference, h2loop, rel. error)`` for the spec's two reference cases."""
    cells, slope = runs["cells"][2], runs["slope"][2]
    std = {"k = 40, 1.5 bar, flat, no PI": (cells, setup.cells.index(40.0)),
           "k = 40, 1.5 bar, slope staircase + PI": (slope, 1)}
    out = []
    for case, ref in REFERENCE.items():
        m, i = std[case]
        for q, r in ref.items():
            h = float(m[q][i])
            floor = _FLOORS[q[q.rindex("["):]]
            out.append((case, q, r, h, abs(h - r) / max(abs(r), floor)))
    return out

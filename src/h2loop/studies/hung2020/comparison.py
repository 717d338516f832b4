"""The values of h2loop's runs that the published numbers of Hung & Lim (2020) compare with.

:func:`values` computes, by ``(case, metric)``, every value that ``studies/data/hung2020_published.toml`` names
(a design left out of the reduced run is :class:`~h2loop.studies.published.NotComputed`, with the reason);
:func:`reference_rows` checks the two reference cases of docs/studies/hung2020.md §3 (full-length runs only).
"""

from __future__ import annotations

from ...models import pem_stack as pem
from ..published import NotComputed

__all__ = ["values", "reference_rows", "REFERENCE", "CAUSES"]

CAUSES = {
    "pedal force": "the paper does not say how the pedal force changes with the rider's mass (h2loop assumes "
                   "F_h = 125 N · M_r / 75 kg, tag C)",
    "nernst": "pressure acts on this model through the Nernst term only (physical-consistency finding 4)",
    "rating": "it is a rating of the hardware, not an output of a run (physical-consistency finding 5)",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`); the published
numbers name theirs (``cause``), among them the findings of :mod:`.consistency` (1: the flows contradict the
stated efficiency; 2: the cell-number sweep fits no monotone model)."""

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



P, F = "mean stack power sweep [W]", "max propulsion force [N]"
X, V = "final distance [m]", "max speed [m/s]"
STAGES = ("flat", "grade 1.7 %", "grade 2.6 %")


def _gain(a, b, what: str):
    """``100 (b/a − 1)`` [%]; NotComputed when a design is missing or ``a`` is 0 (no stack power at k = 10)."""
    if isinstance(a, NotComputed):
        return a
    if isinstance(b, NotComputed):
        return b
    if float(a) == 0.0:
        return NotComputed(f"undefined: {what} = 0")
    return 100.0 * (float(b) / float(a) - 1.0)


def _at(metrics, designs, key, d, name):
    """``metrics[key]`` of design ``d``, or NotComputed when ``d`` is not among the designs run."""
    if d not in designs:
        return NotComputed(f"{name} = {d:g} is not run in the reduced mode", "not run")
    return float(metrics[key][designs.index(d)])


def _sweeps(res) -> dict:
    """The values of the cell-number and pressure sweeps (Sections 3.2 and 3.3)."""
    cells, pres, s = res.cells.metrics, res.pressure.metrics, res.setup
    k = {n: {q: _at(cells, s.cells, q, float(n), "k") for q in (P, F, X, V)} for n in (10, 30, 40)}
    p = {b: {q: _at(pres, s.pressures, q, b, "P_H2") for q in (P, F, X, V)} for b in (1.0, 3.5)}
    out = {("cells", f"stack power [W], k = {n}"): k[n][P] for n in (10, 30, 40)}
    out |= {("cells", f"max propulsion force [N], k = {n}"): k[n][F] for n in (10, 40)}
    out[("cells", "stack power gain, k = 10 -> 30 [%]")] = _gain(k[10][P], k[30][P], "P_fc(k = 10)")
    out[("cells", "distance gain, k = 30 -> 40 [%]")] = _gain(k[30][X], k[40][X], "x(k = 30)")
    out[("cells", "max speed gain, k = 30 -> 40 [%]")] = _gain(k[30][V], k[40][V], "v_max(k = 30)")
    for b in (1.0, 3.5):
        out[("pressure", f"stack power [W], {b:.1f} bar")] = p[b][P]
        out[("pressure", f"max propulsion force [N], {b:.1f} bar")] = p[b][F]
    out[("pressure", "distance gain, 1.0 -> 3.5 bar [%]")] = _gain(p[1.0][X], p[3.5][X], "x(1.0 bar)")
    out[("pressure", "max speed gain, 1.0 -> 3.5 bar [%]")] = _gain(p[1.0][V], p[3.5][V], "v_max(1.0 bar)")
    return out


def values(res, ps) -> dict:
    """Every value the published numbers name, by ``(case, metric)`` (:class:`~.study.Results` ``res``)."""
    rider, slope = res.rider.metrics, res.slope.metrics
    out = {("rider", "distance gain, lightest -> heaviest rider [%]"):
           _gain(rider[X][0], rider[X][-1], "x(lightest rider)"),
           ("rider", "max speed gain, lightest -> heaviest rider [%]"):
           _gain(rider[V][0], rider[V][-1], "v_max(lightest rider)")}
    out |= _sweeps(res)
    for w in ("grade 1.7 %", "grade 2.6 %"):
        out[("slope", f"speed drop without control, {w} [%]")] = 100.0 * float(slope[f"speed drop {w} [-]"][0])
    for w in STAGES:
        out[("slope", f"stack power with control, {w} [W]")] = float(slope[f"mean stack power {w} [W]"][1])
        out[("slope", f"air flow with control, {w} [lpm]")] = float(slope[f"mean air flow {w} [lpm]"][1])
        out[("slope", f"hydrogen flow with control, {w} [lpm]")] = float(slope[f"mean hydrogen flow {w} [lpm]"][1])
    sp = {k.split(".")[-1]: v for k, v in ps.values("plant.stack.").items()}
    out[("stack", "efficiency at 0.978 A/cm² [%]")] = 100.0 * float(pem.efficiency(pem.cell_voltage(0.978, sp), sp))
    out[("motor", "power rating [W]")] = NotComputed("a rating of the motor, compared with the stack powers in "
                                                     "physical-consistency finding 5")
    return out


def reference_rows(res) -> list[tuple]:
    """``(case, quantity, reference, h2loop, rel. error)`` for the two reference cases (:class:`~.study.Results`
    ``res`` of the full-length runs)."""
    cells, slope = res.cells.metrics, res.slope.metrics
    std = {"k = 40, 1.5 bar, flat, no PI": (cells, res.setup.cells.index(40.0)),
           "k = 40, 1.5 bar, slope staircase + PI": (slope, 1)}
    out = []
    for case, ref in REFERENCE.items():
        m, i = std[case]
        for q, r in ref.items():
            h = float(m[q][i])
            floor = _FLOORS[q[q.rindex("["):]]
            out.append((case, q, r, h, abs(h - r) / max(abs(r), floor)))
    return out

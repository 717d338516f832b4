"""Hung & Lim (2020): the fuel-cell pedal-assist bicycle, its design sweeps and the slope test, reproduced.

``reproduce(out_dir)`` runs parameter set ``hung2020`` (the reference specification's complete model) through
the paper's scenarios, each family as one vmapped batch (:func:`h2loop.sim.batch`):

- Fig. 3: human power only (motor unpowered, d ≡ 0), rider mass 55-95 kg with F_h = 125 N · M_r / 75 kg;
- Figs. 4-6: k = 10, 20, 30, 40 cells at 1.5 bar, flat road, no speed control;
- Figs. 7-9: hydrogen pressure 1.0-3.5 bar at k = 40;
- Fig. 10: the grade staircase 0 → 1.7 % (40 s) → 2.6 % (80 s), without and with PI speed control.

It writes ``out_dir/hung2020/comparison.csv`` (published numbers from
``studies/data/hung2020_published.toml``), the figures and ``report.md`` with the reference values of an
independent implementation (docs/studies/hung2020.md §3) and the physical-consistency findings
(:mod:`h2loop.studies.hung2020_consistency`).
Metrics follow the spec: stack power, flows and speeds are window means of the logged samples, forces and
speeds ``max`` over the run, distances final values.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from .. import params as param_registry
from .. import sim
from ..core.scenario import Scenario, SolverOptions
from ..core.signal import Constant
from ..io.atomic import write_text
from ..models import pem_stack as pem
from ..systems import bicycle as bike
from . import hung2020_consistency as consistency
from . import hung2020_figures as figs
from .comparison import fmt_number, load_published, markdown_table, write_comparison
from .hung2020_rows import CAUSES, comparison_rows, reference_rows
from .start import begin

__all__ = ["reproduce", "Setup", "FULL", "QUICK", "run_all"]

STUDY = "hung2020"
TITLE = "Hung & Lim (2020): fuel-cell pedal-assist bicycle"
RK4 = SolverOptions("rk4", 1e-3)


@dataclasses.dataclass(frozen=True)
class Setup:
    """Durations and designs of one reproduction (the full paper, or the reduced test version)."""

    duration: float
    stages: tuple[float, float]
    cells: tuple[float, ...]
    pressures: tuple[float, ...]
    masses: tuple[float, ...]

    @property
    def windows(self) -> dict:
        """The spec's windows, scaled to the stages: last 5 s of each stage, last 10 s for the sweep."""
        (t1, t2), T = self.stages, self.duration
        return {"flat": (t1 - 5, t1), "grade 1.7 %": (t2 - 5, t2), "grade 2.6 %": (T - 5, T),
                "sweep": (T - 10, T)}

    @property
    def flat_max_window(self) -> tuple[float, float]:
        """The last 10 s of the flat stage ([30, 40) s in the paper's run)."""
        return (self.stages[0] - 10, self.stages[0])


FULL = Setup(120.0, (40.0, 80.0), (10.0, 20.0, 30.0, 40.0), (1.0, 1.5, 2.0, 2.5, 3.0, 3.5),
             (55.0, 65.0, 75.0, 85.0, 95.0))
QUICK = Setup(20.0, (8.0, 14.0), (10.0, 40.0), (1.0, 3.5), (55.0, 95.0))


def _variants(system, ps, designs, tree=0):
    """The stacked pytree (plant: ``tree=0``; the controller: 1) of ``designs`` (key → value), each validated
    against the parameter set's ranges and applied through the system's binding."""
    out = []
    for d in designs:
        ps.with_overrides(d)  # range checks
        pp, cps = system.values_for(d)
        out.append(pp if tree == 0 else cps[0])
    return sim.stack(out)


def run_all(setup: Setup, progress=None) -> dict:
    """Run every scenario family of the study; return ``{family: (trajectory, labels, metrics)}``."""
    say = progress or (lambda step: None)
    ps = param_registry.load(STUDY)
    system = bike.build(ps)
    plant, ctrls = system.plant, system.controllers
    T = setup.duration
    flat = Scenario(T, {"grade": Constant(0.0)}, solver=RK4)
    t1, t2 = setup.stages
    slope = Scenario(T, {"grade": bike.slope_staircase((0.0, t1, t2))}, solver=RK4)
    out = {}

    def done(name, traj, labels, pp=None):
        traj = bike.with_outputs(traj, plant, pp)  # the engine logs states, inputs and V_s only
        out[name] = (traj, labels, bike.metrics(traj.columns, setup.windows, setup.flat_max_window))

    say("Fig. 3: human power only, rider masses")
    m0, f0 = ps["plant.rider.mass"], ps["plant.rider.pedal_force"]
    human = Scenario(T, {"grade": Constant(0.0), "converter ratio": Constant(0.0)}, solver=RK4,
                     tick=ps["controller.sample_time"])
    pp = _variants(system, ps, [{"plant.rider.mass": m, "plant.rider.pedal_force": f0 * m / m0}
                                for m in setup.masses])
    done("rider", sim.batch(plant, None, human, plant_params=pp), [f"M_r = {m:g} kg" for m in setup.masses],
         pp)

    say("Figs. 4-6: number of cells")
    pp = _variants(system, ps, [{"plant.stack.cells": k} for k in setup.cells])
    done("cells", sim.batch(plant, ctrls, flat, plant_params=pp), [f"k = {k:g}" for k in setup.cells], pp)

    say("Figs. 7-9: hydrogen pressure")
    pp = _variants(system, ps, [{"plant.stack.fuel_pressure": p} for p in setup.pressures])
    done("pressure", sim.batch(plant, ctrls, flat, plant_params=pp),
         [f"P_H2 = {p:g} bar" for p in setup.pressures], pp)

    say("Fig. 10: slope without and with control")
    cps = _variants(system, ps, [{"controller.speed_control": False}, {"controller.speed_control": True}], tree=1)
    done("slope", sim.batch(plant, ctrls, slope, controller_params=cps),
         ["without control", "with PI control"])
    return out


def _figures(runs, ps, d: Path) -> list[Path]:
    paths = []
    tr, lab, _ = runs["rider"]
    paths.append(figs.fig_rider_mass(tr, lab, d / "fig03_rider_mass.png"))
    for family, first, what in (("cells", 4, "number of cells"), ("pressure", 7, "hydrogen pressure")):
        tr, lab, _ = runs[family]  # Figs. 4-6 and 7-9: stack power, propulsion force, distance and velocity
        paths.append(figs.fig_time_series(tr, "stack power [W]", lab, d / f"fig{first:02d}_{family}_power.png",
                                          f"Fig. {first}: stack power, {what}", "stack power [W]"))
        paths.append(figs.fig_force(tr, lab, d / f"fig{first + 1:02d}_{family}_force.png",
                                    f"Fig. {first + 1}: propulsion force, {what}"))
        paths.append(figs.fig_motion(tr, lab, d / f"fig{first + 2:02d}_{family}_motion.png",
                                     f"Fig. {first + 2}: {what}"))
    tr, lab, _ = runs["slope"]
    paths.append(figs.fig_slope(tr, lab, d / "fig10_slope.png"))
    sp = {k.split(".")[-1]: v for k, v in ps.values("plant.stack.").items()}
    curves = [pem.polarization_curve({**sp, "fuel_pressure": p}, n=300) for p in (1.0, 3.5)]
    paths.append(figs.fig_polarization(curves, ["1.0 bar", "3.5 bar"], d / "stack_polarization.png"))
    return paths


def reproduce(out_dir, quick: bool = False, progress=None) -> dict:
    """Reproduce the study into ``out_dir/hung2020`` (``quick``: 20 s runs, fewer designs, for tests).

    Returns a summary: ``title``, ``rows`` (:class:`~h2loop.studies.comparison.Row`), ``figures``,
    ``comparison``, ``report``, ``settings`` and ``wall_s``.
    """
    t0 = time.perf_counter()
    setup = QUICK if quick else FULL
    d, ps, say = begin(out_dir, STUDY, progress)
    pub = load_published(STUDY)
    runs = run_all(setup, say)
    say("comparison, figures and report")
    rows = comparison_rows(runs, pub, ps, setup)
    comp = write_comparison(d / "comparison.csv", rows)
    paths = _figures(runs, ps, d)
    ref = reference_rows(runs, setup) if setup == FULL else []
    text, _ = consistency.findings(pub, ps, _contrast(runs, setup))
    report = write_text(d / "report.md", _report(rows, ref, text, paths, setup, quick))
    settings = {"parameter set": ps.name, "solver": "rk4, h = 1 ms, T_s = 10 ms",
                "duration [s]": setup.duration, "mode": "quick" if quick else "full"}
    return {"title": TITLE, "rows": rows, "figures": paths, "comparison": comp, "report": report,
            "captions": {p.name: figs.FIGURES[p.name] for p in paths}, "quick": quick, "settings": settings,
            "causes": CAUSES, "wall_s": time.perf_counter() - t0}


def _contrast(runs, setup):
    slope_m = runs["slope"][2]
    cells_m, pres_m = runs["cells"][2], runs["pressure"][2]
    fuel = [float(slope_m[f"mean hydrogen flow {w} [lpm]"][1])
            for w in ("flat", "grade 1.7 %", "grade 2.6 %")]
    k_power = {k: float(v) for k, v in zip(setup.cells, cells_m["mean stack power sweep [W]"], strict=True)}
    i10, i35 = setup.pressures.index(1.0), setup.pressures.index(3.5)

    def gain(key):
        return 100 * (float(pres_m[key][i35]) / float(pres_m[key][i10]) - 1)

    return {"pi_fuel_lpm": fuel, "k_power": k_power,
            "force_max": float(cells_m["max propulsion force [N]"][setup.cells.index(40.0)]),
            "pressure_gain": (gain("mean stack power sweep [W]"), gain("max speed [m/s]"),
                              gain("final distance [m]"))}


def _report(rows, ref, findings, paths, setup, quick) -> str:
    lines = [f"# {TITLE}", ""]
    if quick:
        t1, t2 = setup.stages
        lines += [f"*Reduced run ({setup.duration:g} s, stages at {t1:g} / {t2:g} s, "
                  "fewer designs): the numbers below are not the paper's scenario.*", ""]
    lines += ["Parameter set `hung2020`: the paper's equations (1)-(21) completed as docs/studies/hung2020.md "
              "describes (every constant tagged P given / T typical / C calibrated / N numerical in "
              "`params/hung2020.toml`). RK4 with h = 1 ms, controller and grade sampled every 10 ms. Stack "
              "power, flows and stage speeds are means over the last 5 s of each stage ([110, 120) s for the "
              "cell and pressure sweeps); forces and velocities are maxima; distances are final values.", "",
              "## Published versus reproduced", "", markdown_table(rows)]
    if ref:
        lines += ["## Reference values of an independent implementation", "",
                  "The same model implemented independently (RK4, 1 ms; docs/studies/hung2020.md §3) against "
                  "h2loop (values to 4 digits; the relative error is computed on the full values):", "",
                  "| case | quantity | reference | h2loop | rel. error |", "|---|---|---|---|---|"]
        lines += [f"| {c} | {q} | {fmt_number(r)} | {fmt_number(h)} | {e:.1e} |" for c, q, r, h, e in ref]
        lines.append("")
    lines += ["## Physical consistency of the published numbers", ""]
    for f in findings:
        lines += [f, ""]
    lines += ["## Figures", ""]
    for p in paths:
        lines += [f"![{figs.FIGURES[p.name]}]({p.name})", ""]
    return "\n".join(lines)

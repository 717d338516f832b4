"""The ethanol-to-wheel chain as a study: ethanol → reformer → condenser → PrOx → buffer → PEM stack → bicycle.

``reproduce(out_dir)`` (``h2loop study ethanol_bicycle --out DIR``) runs parameter set ``ethanol_bicycle``
(docs/models/chain.md) under its tick scheme (solver ``"cosim"``):

- the 1 h staircase ride and the flat ride: ethanol per km, system and wheel efficiency, the balances
  (downstream atoms, the H2 ledger, the across-reformer residual R_e);
- the pure-hydrogen bicycle (hung2020) on the same route and speed loop: distance, stack energy, hydrogen, and
  the cost of a ride (warm wall time) against the chain's;
- the reformer tunings Table 3 (García et al. 2012), SIMC (the set) and optimised (SIMC refined by Nelder-Mead
  on the chain's buffer pressure and CO/H2 ratio errors);
- the buffer sweep, volume × pressure set-point × tuning, through ``h2loop sweep`` (sweep files in the study's
  folder): the smallest buffer that never starves the stack and the worst anode CO.

It writes ``out_dir/ethanol_bicycle/``: ``summary.json``, ``comparison.csv`` (against the reference values of
docs/studies/ethanol_bicycle.md §2, kept in ``studies/data/ethanol_bicycle_published.toml``), the figures,
``report.md`` and the sweeps. ``quick`` runs a 240 s ride, 5 optimisation rides of 240 s and a 130 s sweep of
12 designs (no flat ride).
"""

from __future__ import annotations

import dataclasses
import json
import time

import numpy as np

from ..io.atomic import write_text
from . import ethanol_bicycle_figures as figs
from .comparison import load_published, write_comparison
from .ethanol_bicycle_rows import CAUSES, comparison_rows, report_text
from .ethanol_bicycle_runs import bicycle_ride, chain_ride, optimise_tuning, tuning_gains
from .ethanol_bicycle_sweep import minimum_volume, run_buffer_sweeps
from .start import begin

__all__ = ["reproduce", "Setup", "FULL", "QUICK", "declared_figures"]

STUDY = "ethanol_bicycle"
TITLE = "The ethanol-to-wheel chain: reformer, PrOx, buffer, PEM stack and bicycle in one simulation"
TABLE3 = (4e-2, 7.3e-3, -0.9, -0.6)
"""García et al. (2012) Table 3, structure 1 (K_p1, K_i1, K_p2, K_i2)."""


@dataclasses.dataclass(frozen=True)
class Setup:
    """Durations and designs of one run of the study (full, or the reduced test version)."""

    duration: float
    sweep_duration: float
    volumes: tuple[float, ...]
    setpoints: tuple[float, ...]
    opt_duration: float
    opt_evaluations: int
    flat: bool


FULL = Setup(3600.0, 3600.0, tuple(np.arange(2.0, 21.0, 1.0) / 1000.0), tuple(np.round(np.arange(1.6, 2.45, 0.1),
                                                                                        2)), 360.0, 20, True)
QUICK = Setup(240.0, 130.0, (0.005, 0.020), (2.0, 2.4), 240.0, 5, False)


def declared_figures(quick: bool = False) -> dict:
    """The figures ``reproduce(quick=quick)`` writes: the same set in both modes."""
    return dict(figs.FIGURES)


def reproduce(out_dir, quick: bool = False, progress=None) -> dict:
    """Run the study into ``out_dir/ethanol_bicycle`` (``quick``: reduced runs for tests and the demo)."""
    t0 = time.perf_counter()
    setup = QUICK if quick else FULL
    d, ps, say = begin(out_dir, STUDY, progress)
    runs = {"ps": ps}
    say(f"chain ride, staircase, {setup.duration:g} s")
    runs["stair"] = chain_ride(ps, setup.duration)
    if setup.flat:
        say(f"chain ride, flat, {setup.duration:g} s")
        runs["flat"] = chain_ride(ps, setup.duration, flat=True)
    say(f"pure-hydrogen bicycle, same route, {setup.duration:g} s")
    runs["bicycle"] = bicycle_ride(ps, setup.duration)
    tunings = tuning_gains(ps, TABLE3)
    say(f"optimised reformer tuning ({setup.opt_evaluations} rides of {setup.opt_duration:g} s)")
    runs["optimised"] = optimise_tuning(ps, tunings["SIMC"], setup.opt_duration, setup.opt_evaluations)
    tunings["optimised"] = runs["optimised"]["gains"]
    runs["tunings"] = tunings
    runs["sweep"] = run_buffer_sweeps(d, tunings, setup.sweep_duration, setup.volumes, setup.setpoints, say)
    runs["minimum"] = minimum_volume(runs["sweep"])
    say("comparison, figures and report")
    summary = _summary(runs, setup, quick)
    write_text(d / "summary.json", json.dumps(summary, indent=2) + "\n")
    rows = comparison_rows(runs, load_published(STUDY), setup)
    comp = write_comparison(d / "comparison.csv", rows)
    c = runs["stair"]["traj"].columns
    paths = [figs.fig_ride(c, ps["controller.buffer.pressure_setpoint"], ps["controller.pas.derate_pressures"],
                           d / "chain_ride.png"),
             figs.fig_co(c, ps["plant.stack.co_tolerance"], d / "chain_co.png"),
             figs.fig_buffer_map(runs["sweep"], d / "chain_buffer_map.png")]
    report = write_text(d / "report.md", report_text(TITLE, runs, summary, rows, setup, quick))
    settings = {"parameter set": ps.name, "solver": "cosim (1 s tick, reformer 50 ms, bicycle 1 ms, "
                "buffer 0.1 s)", "duration [s]": setup.duration, "mode": "quick" if quick else "full"}
    return {"title": TITLE, "rows": rows, "figures": paths, "comparison": comp, "report": report,
            "captions": {p.name: figs.FIGURES[p.name] for p in paths}, "quick": quick, "settings": settings,
            "causes": CAUSES, "summary": summary, "wall_s": time.perf_counter() - t0}


def _summary(runs, setup, quick) -> dict:
    """The study's numbers for ``summary.json`` (see the module docstring)."""
    s = runs["stair"]
    m, b, bike = s["summary"], s["balances"], runs["bicycle"]
    scale = np.max(np.abs(b["atoms in"]), axis=0)
    fed = _fed_atoms(s["traj"].columns)
    res = s["residual"]
    frac = np.abs(res[1:]) / np.maximum(fed[1:], 1e-300)
    best = runs["minimum"]["overall"]
    co = [float(np.nanmax(t["max anode CO [ppm]"])) for t in runs["sweep"].values()]
    out = {"mode": "quick" if quick else "full", "duration [s]": setup.duration,
           "ethanol per km [g/km]": m["ethanol per km [g/km]"],
           "system efficiency [-]": m["system efficiency [-]"], "wheel efficiency [-]": m["wheel efficiency [-]"],
           "minimum buffer volume [L]": None if best is None else best[0],
           "minimum buffer volume at": None if best is None else {"tuning": best[1], "setpoint [bar]": best[2]},
           "worst anode CO [ppm]": max(co), "ride max anode CO [ppm]": m["max anode CO [ppm]"],
           "simulation wall time [s]": s["wall"], "simulation CPU time [s]": s["cpu"],
           "pure-hydrogen bicycle wall time [s]": bike["wall"], "pure-hydrogen bicycle CPU time [s]": bike["cpu"],
           "ride cost ratio [-]": s["wall"] / bike["wall"], "ride CPU ratio [-]": s["cpu"] / bike["cpu"],
           "atom balance closure [-]": dict(zip("CHON", (np.max(np.abs(b["atoms"]), axis=0) / scale).tolist(),
                                                strict=True)),
           "H2 ledger residual [mol]": float(np.max(np.abs(b["H2 ledger"]))),
           "reformer residual [mol]": dict(zip("CHO", res[-1].tolist(), strict=True)),
           "reformer residual peak fraction [-]": dict(zip("CHO", np.max(frac, axis=0).tolist(), strict=True)),
           "pure-hydrogen bicycle": {"distance [m]": bike["distance"], "stack energy [J]": bike["energy"],
                                     "hydrogen used [mol]": bike["hydrogen"],
                                     "fuel pressure [bar]": bike["fuel pressure"]},
           "chain": {k: v for k, v in m.items() if isinstance(v, float)},
           "tunings": runs["tunings"], "optimisation": {k: v for k, v in runs["optimised"].items() if k != "gains"},
           "sweep designs": int(sum(len(t["volume [L]"]) for t in runs["sweep"].values())),
           "sweep wall time [s]": float(sum(t["wall [s]"] for t in runs["sweep"].values())),
           "minimum buffer volume per tuning [L]": {k: v["any"] for k, v in runs["minimum"]["per tuning"].items()}}
    if "flat" in runs:
        out["flat"] = {k: v for k, v in runs["flat"]["summary"].items() if isinstance(v, float)}
    return out


def _fed_atoms(c) -> np.ndarray:
    """C, H, O atoms fed to the reformer up to each row [mol]."""
    return (np.outer(c["ethanol used [mol]"], [2.0, 6.0, 1.0]) + np.outer(c["water used [mol]"], [0.0, 2.0, 1.0]))

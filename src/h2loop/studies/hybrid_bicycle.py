"""The hybrid study (hybrid.md §8): can a 20-35-cell stack plus a battery ride the hung2020 slopes at
10.19 m/s that the stack-only bicycle needs 35-40 cells for, and at what hydrogen per km?

Stack cells × battery capacity × energy manager (thermostat, follower, fuzzy, ECMS) on the reference routes,
each energy manager and route one ``h2loop sweep`` (:mod:`.hybrid_bicycle_runs`): R1 on every cell count
20-40 × 4-16 Ah (1092 designs), R2 (four laps of the hills) on the spec's 5 × 3 grid (60 designs); the
stack-only e-bike at the same stack sizes on the same routes by distance is the baseline. It reports hydrogen
g/km (raw and SOC-corrected), final SOC deviation, stack power ramp statistics, time above the motor rating,
the Pareto front of hydrogen per km against stack size and the answer (:mod:`.hybrid_bicycle_analysis`).
``quick``: R1 only, the follower at k = 20 and 40 with 8 Ah (2 designs), baseline at the same two stacks.

``summary.json`` carries ``"energy balance residual [-]"``: the largest residual of the energy closure
``E_fc + E_bch = E_md + (1 − η_fc) E_fc + E_bl`` over every design, relative to ``max(E_fc + |E_bch|, 1 J)``.
"""

from __future__ import annotations

import time
from pathlib import Path

from .. import params as registry
from ..core.errors import H2loopError
from ..io.atomic import write_text
from ..io.results import write_json
from .comparison import load_published, markdown_table, write_comparison
from .hybrid_bicycle_analysis import CELLS, M, answer, designs_table, pareto_front
from .hybrid_bicycle_report import CAUSES, FIGURES, figure_maps, figure_pareto, figure_ramps, report_text, rows
from .hybrid_bicycle_runs import baselines, run_sweeps

__all__ = ["reproduce", "declared_figures", "STUDY"]

STUDY = "hybrid_bicycle"
PARAMS = "hung2020_hybrid"
"""The study's parameter set (hybrid.md §9: ``hung2020`` + the hybrid keys), named apart from the study."""
RESIDUAL_LIMIT = 1e-6


def declared_figures(quick: bool = False) -> dict:
    """The figures ``reproduce(quick=quick)`` writes (the same in both modes)."""
    return dict(FIGURES)


def reproduce(out_dir, quick=False, progress=None) -> dict:
    """Run the study; write the sweeps, comparison.csv, report.md, summary.json, figures; return the summary."""
    t_start = time.perf_counter()
    out, ps, say = _begin(out_dir, progress)
    frames, info = run_sweeps(out, quick, say)
    df = designs_table(frames)
    if (df["status"] != "ok").any():
        bad = df[df["status"] != "ok"].iloc[0]
        raise H2loopError(f"hybrid study: {int((df['status'] != 'ok').sum())} design(s) did not run, e.g. "
                          f"{bad['ems']} {bad['route']} k = {bad[CELLS]:g}: {bad['message']}")
    say("stack-only baseline")
    bases = baselines(quick)
    answers = [answer(df, bases[r], r) for r in sorted(set(df["route"]))]
    residual = float(df[M("energy balance residual [-]")].max())
    table_rows = rows(load_published(STUDY), df, bases)
    write_comparison(out / "comparison.csv", table_rows)

    say("figures and report")
    figs = [figure_pareto(df, bases["R1"], out / "pareto_h2_cells.png"), figure_maps(df, out / "maps_R1.png"),
            figure_ramps(df, out / "ramps_R1.png")]
    front = pareto_front(df[df["route"] == "R1"])
    write_text(out / "report.md", report_text(df, bases, answers, info, residual, markdown_table(table_rows), quick))
    wall = time.perf_counter() - t_start
    summary = {"study": STUDY, "quick": quick, "designs": int(len(df)), "energy balance residual [-]": residual,
               "energy balance residual within 1e-6": residual <= RESIDUAL_LIMIT, "answers": answers,
               "stack-only baseline": {r: {f"{k:g}": v for k, v in b.items()} for r, b in bases.items()},
               "Pareto front R1": [{"cells": float(r[CELLS]), "energy manager": r["ems"],
                                    "capacity [A h]": float(r["plant.battery.capacity"]),
                                    "SOC-corrected hydrogen [g/km]": float(r[M("SOC-corrected hydrogen [g/km]")])}
                                   for _, r in front.iterrows()],
               "sweeps": info, "wall time [s]": wall}
    write_json(summary, out / "summary.json")
    settings = {"parameter set": ps.name, "solver": "rk4 (step 1 ms), ticks 10 ms, EMS 0.1 s",
                "designs": int(len(df)), "quick": quick}
    return {"title": "Hybrid bicycle: fuel cell + battery, four energy managers on the hung2020 routes",
            "rows": table_rows, "figures": [str(f) for f in figs], "wall_s": wall, "quick": quick,
            "captions": dict(FIGURES), "causes": CAUSES, "settings": settings,
            "report": str(out / "report.md"), "comparison": str(out / "comparison.csv"),
            "energy balance residual [-]": residual, "answers": answers}


def _begin(out_dir, progress):
    """As :func:`.start.begin`, with the parameter set :data:`PARAMS` (not the set named as the study)."""
    out = Path(out_dir) / STUDY
    out.mkdir(parents=True, exist_ok=True)
    return out, registry.load(PARAMS), progress or (lambda message: None)

"""Study garcia2012: decentralised PI control of the three-stage ethanol steam reformer (seed 003).

García, Serra, Llorca, Riera (2012), "Design of linear controllers applied to an ethanol steam reformer for
PEM fuel cell applications", on the model of docs/models/reformer.md (parameter set
``garcia2012``): Table 2 and the 11 s delay; the steady-state gains, RGA, CN and MRI of all 30 pairings
(§11 finite-difference definition); ZN (reaction curve) and SIMC tuning from simulated steps; the five
structures of Table 1 with Table 3's gains and with h2loop's gains on the published set-point scenarios
(Figs. 1-4), reachability of each target on this model, 2 % disturbance steps of the non-manipulated inputs
(section 5), structure 1 from OP1-OP4 (Figs. 5-6), and the paper's qualitative claims checked with numbers.
An optimisation tuner (garcia2012_optimise: SIMC refined by Nelder-Mead on ISE + λ·effort) adds a third set
of gains per structure. ``quick=True`` runs structure 1 only, on short horizons (the test), with a tiny
optimisation budget.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..analysis import condition_number, finite_difference_gains, mri, rank_pairings, rga
from ..io.atomic import write_text
from ..io.results import write_json
from ..systems import reformer as ref
from . import garcia2012_figures as figs
from . import garcia2012_optimise as opt
from . import garcia2012_runs as runs
from .comparison import load_published, markdown_table, write_comparison
from .garcia2012_markdown import report_text
from .garcia2012_report import CAUSES, claims, rows
from .start import begin

__all__ = ["reproduce", "STUDY"]

STUDY = "garcia2012"
NON_MANIPULATED = {
    s: tuple(n for n in runs.INPUT_NAMES if n not in ref.STRUCTURES[s]) for s in ref.STRUCTURES
}
OPS = {
    "OP1 (F_E +10 %)": "F_E",
    "OP2 (F_W +10 %)": "F_W",
    "OP3 (T_in +10 %)": "T_in",
    "OP4 (T_F2 +10 %)": "T_F2",
}


def _each(fn, items) -> dict:
    """``{s: fn(s)}`` for the items (structures, inputs, operating points), two at a time on two threads (JAX
    releases the GIL while compiled code runs; the runs are independent, so the numbers do not depend on the
    order). Items in order: the dict's order is the items'."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(zip(items, pool.map(fn, items), strict=True))


def _scenario(s, quick):
    sc = dict(ref.SETPOINT_SCENARIOS[s])
    if quick:
        sc.update(duration=500.0, H2=(250.0, sc["H2"][1]), CO=(50.0, sc["CO"][1]))
    return sc


def _refs(sc):
    return ((sc["H2"][0], 1.0, 1.0 + sc["H2"][1]), (sc["CO"][0], 1.0, 1.0 + sc["CO"][1]))


def _setpoint_metrics(ctx, tr, s, sc, **kw):
    co = runs.change_metrics(ctx, tr, s, sc["CO"][0], sc["H2"][0], 1, **kw)
    h2 = runs.change_metrics(ctx, tr, s, sc["H2"][0], sc["duration"], 0, **kw)
    return {"CO change": co, "H2 change": h2}


def _disturbance_metrics(ctx, tr, s, times, duration):
    out = {}
    t = tr.t
    for k, (name, t0) in enumerate(zip(NON_MANIPULATED[s], times, strict=True)):
        t1 = times[k + 1] if k + 1 < len(times) else duration
        m = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
        # deviation from the references, counted from its value when this step is applied (the previous
        # step may not have been rejected fully yet)
        dev = {
            o: np.asarray(tr[f"{o} [mol/s]"])[m] / np.asarray(tr[ref.column(r)])[m] - 1
            for o, r in zip(runs.OUTPUT_NAMES, ref.REFERENCES, strict=True)
        }
        dev = {o: d - d[0] for o, d in dev.items()}
        out[name] = {f"peak {o} [%]": float(100 * dev[o][np.argmax(np.abs(dev[o]))]) for o in dev} | {
            f"end {o} [%]": float(100 * dev[o][-1]) for o in dev
        }
    return out


def reproduce(out_dir, quick=False, progress=None) -> dict:
    """Run the study; write comparison.csv, report.md, figures and summary.json; return a summary."""
    t_start = time.perf_counter()
    out, ps, say = begin(out_dir, STUDY, progress)
    ctx = runs.context(ps)
    res = {"quick": quick, "y0": ctx.y0.tolist(), "u0": ctx.u0.tolist()}

    say("steady state, gain matrix, the 30 pairings")
    G = finite_difference_gains(lambda u: ctx.steady(u)[0], ctx.u0, h=0.01)
    G10 = finite_difference_gains(lambda u: ctx.steady(u)[0], ctx.u0, h=0.10, scheme="forward")
    res["G"], res["G_10pct"] = G.tolist(), G10.tolist()
    res["ranking"] = rank_pairings(G, runs.INPUT_NAMES, runs.OUTPUT_NAMES)
    res["structures"] = {}
    for s, names in ref.STRUCTURES.items():
        S = G[:, [runs.INPUT_NAMES.index(n) for n in names]]
        res["structures"][s] = {
            "lambda11": float(rga(S)[0, 0]),
            "CN": float(condition_number(S)),
            "MRI": float(mri(S)),
        }
    X = ctx.plant.stage_arrays(ctx.plant.initial_state(ctx.plant.params))
    a_in = np.asarray(ctx.plant.atoms(np.array([ctx.u0[0], 0, ctx.u0[1], 0, 0, 0, 0.0])))
    res["atom_closure"] = float(np.max(np.abs(np.asarray(ctx.plant.atoms(X[2, -1, :7])) / a_in - 1)))

    say("open-loop steps (pure delay, FOPDT fits)")
    dur_ol = 300.0 if quick else 1000.0
    t, h2, _ = runs.open_loop_step(ctx, "F_E", 0.10, dur_ol)
    final = ctx.steady(ctx.u0 * np.array([1.1, 1, 1, 1, 1, 1]))[0, 0]
    frac = (h2 - h2[0]) / (final - h2[0])
    k = int(np.argmax(frac >= 0.02))
    res["t2"] = float(t[k - 1] + (0.02 - frac[k - 1]) * (t[k] - t[k - 1]) / (frac[k] - frac[k - 1]))
    used = {"F_E", "F_W"} if quick else {n for s in ref.STRUCTURES for n in ref.STRUCTURES[s]}
    # the 1 % steps on two threads: they reuse the loop the 10 % step above compiled
    steps = _each(lambda n: (*runs.open_loop_step(ctx, n, 0.01, dur_ol), 0.01), sorted(used))
    tuned, res["tuning"] = {}, {}
    todo = (1,) if quick else tuple(ref.STRUCTURES)
    for s in todo:
        tn = runs.tune(ctx, s, steps)
        res["tuning"][s] = tn
        pick = [tn[f"loop{k}"]["simc"] or tn[f"loop{k}"]["zn"] for k in (1, 2)]
        tuned[s] = (pick[0].kp, pick[0].ki, pick[1].kp, pick[1].ki)

    say("optimisation tuner (ISE + λ·effort, Nelder-Mead from SIMC)")
    # the five structures share one compiled loop (garcia2012_pairing): compile it once here, before two
    # threads would both miss the cache and compile it twice
    opt.cost(ctx, todo[0], tuned[todo[0]])
    res["optimised"] = _each(lambda s: opt.optimise(ctx, s, tuned[s], 15 if quick else 20), todo)

    say("reachability of the published targets")
    res["reach"] = {}
    for s in ref.STRUCTURES:
        sc = ref.SETPOINT_SCENARIOS[s]
        res["reach"][s] = {
            "published": runs.reachability(ctx, s, sc["H2"][1], sc["CO"][1], G),
            "CO only": runs.reachability(ctx, s, 0.0, sc["CO"][1], G),
            "10 %/10 %": runs.reachability(ctx, s, 0.10, 0.10, G),
        }

    say("closed loops: published and tuned gains, disturbances")

    def closed_loops(s):
        sc = _scenario(s, quick)
        say(f"structure {s}")
        kept, closed, wall = {}, {}, 0.0
        gains = (("Table 3", ref.gains(ps, s)), ("h2loop SIMC", tuned[s]), ("h2loop optimised",
                 res["optimised"][s]["gains"]))
        for label, g in gains:
            t_run = time.perf_counter()
            tr = runs.closed_loop(ctx, s, g, sc["duration"], _refs(sc))
            if label != "h2loop optimised":  # the figures keep the published and SIMC runs
                kept[label] = tr
            else:
                wall = time.perf_counter() - t_run
            closed[label] = {"gains": list(map(float, g))} | _setpoint_metrics(ctx, tr, s, sc)
        times = [sc["duration"] * (0.1 + 0.2 * k) for k in range(4)]
        dist = {n: (tk, 1.0, 1.02) for n, tk in zip(NON_MANIPULATED[s], times, strict=True)}
        tr = runs.closed_loop(ctx, s, tuned[s], sc["duration"], dist=dist)
        return kept, closed, _disturbance_metrics(ctx, tr, s, times, sc["duration"]), wall

    traj, res["closed"], res["disturbance"] = {}, {}, {}
    for s, (kept, closed, dist_metrics, wall) in _each(closed_loops, todo).items():
        traj[s], res["closed"][s], res["disturbance"][s] = kept, closed, dist_metrics
        res["optimised"][s]["setpoint test"] = closed["h2loop optimised"]
        res["optimised"][s]["wall [s]"] += wall

    res["optimisation wall time [s]"] = sum(v["wall [s]"] for v in res["optimised"].values())

    say("structure 1 from OP1-OP4")
    sc = _scenario(1, quick)
    op_runs, res["ops"] = {"nominal": traj[1]["Table 3"]}, {}

    def from_op(label):  # structure 1's compiled loop (same length) serves all four, two at a time
        u_op = ctx.u0.copy()
        u_op[runs.INPUT_NAMES.index(OPS[label])] *= 1.10
        tr = runs.closed_loop(ctx, 1, ref.gains(ps, 1), sc["duration"], _refs(sc), u_op=u_op)
        return tr, _setpoint_metrics(ctx, tr, 1, sc, y0=ctx.steady(u_op)[0], u_nom=u_op)

    for label, (tr, metrics) in _each(from_op, list(OPS)[:1] if quick else list(OPS)).items():
        op_runs[label], res["ops"][label] = tr, metrics
    res["ops"]["nominal"] = res["closed"][1]["Table 3"]

    say("figures, comparison, report")
    u_nom = dict(zip(runs.INPUT_NAMES, ctx.u0, strict=True))
    figures = [
        figs.outputs_figure(
            out / "fig1_structure1_outputs.png",
            traj[1],
            "Fig. 1: structure 1, +10 % CO ref at 50 s, +10 % H2 ref at 400 s",
        ),
        figs.inputs_figure(
            out / "fig2_structure1_inputs.png",
            traj[1],
            ref.STRUCTURES[1],
            u_nom,
            "Fig. 2: structure 1, manipulated variables",
        ),
    ]
    if not quick:
        figures.append(
            figs.outputs_figure(
                out / "fig3_structure2_outputs.png",
                traj[2],
                "Fig. 3: structure 2, +1 % CO ref at 500 s, +1 % H2 ref at 7200 s",
            )
        )
        figures.append(
            figs.outputs_figure(
                out / "fig4_structure3_outputs.png",
                traj[3],
                "Fig. 4: structure 3, +10 % CO ref at 50 s, +5 % H2 ref at 4000 s",
            )
        )
    figures.append(
        figs.op_figure(out / "fig5_op_h2.png", op_runs, "F_H2", "Fig. 5: structure 1 from OP1-OP4, F_H2")
    )
    figures.append(
        figs.op_figure(out / "fig6_op_co.png", op_runs, "F_CO", "Fig. 6: structure 1 from OP1-OP4, F_CO")
    )

    published = load_published(STUDY)
    table = rows(res, published)
    write_comparison(out / "comparison.csv", table)
    res["claims"] = claims(res)
    captions = {Path(f).name: figs.FIGURES[Path(f).name] for f in figures}
    write_text(out / "report.md", report_text(res, markdown_table(table), captions))
    wall = time.perf_counter() - t_start
    res["wall time [s]"] = wall
    write_json(_jsonable(res), out / "summary.json")
    return {
        "title": "García et al. (2012): decentralised PI control of an ethanol steam reformer",
        "settings": {"parameter set": ctx.params.name, "solver": f"{runs.SOLVER.method} (rtol "
                     f"{runs.SOLVER.rtol:g}, atol {runs.SOLVER.atol:g}; structure 5's closed loops "
                     f"{runs.SOLVER_BY_STRUCTURE[5].method}), PI sample time 1 s",
                     "nodes per stage": ctx.plant.nodes, "quick": quick},
        "rows": table,
        "figures": [str(f) for f in figures],
        "captions": captions,
        "causes": CAUSES,
        "quick": quick,
        "wall_s": wall,
        "results": res,
        "report": str(out / "report.md"),
        "comparison": str(out / "comparison.csv"),
    }


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, bool | int | float | str) or v is None:
        return v
    if hasattr(v, "as_dict"):
        return v.as_dict()
    return str(v)

"""The García et al. (2012) study: its cases run by section of the paper, measured, compared and reported.

The study runs in steps, each a :class:`~h2loop.studies.sweep_case.Computation` reading the steps before it,
because the later runs need what the earlier ones found: the model and its steady map, the pairing analysis,
the open-loop steps (section 3) and their tuning, the optimisation tuner (from the SIMC gains), the
reachability of the targets, the set-point and disturbance tests (with Table 3's and the tuned gains) and
structure 1 from the operating points. Each step's simulations are declared cases (:mod:`.cases`) run two at a
time (:func:`.cases.run_all`).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

from ...systems import reformer as ref
from ..base import Study
from ..sweep_case import Computation
from . import (
    claims,
    comparison,
    controllability,
    disturbance,
    figures,
    operating_points,
    reachability,
    report,
    setpoint,
)
from . import optimise as opt
from . import tuning as tn
from .cases import FULL, QUICK, Setup, run_all
from .model import SOLVER, SOLVER_BY_STRUCTURE, context
from .results import Results, StructureTests, Tests
from .summary import summary

__all__ = ["Garcia2012"]


class Garcia2012(Study):
    """García, Serra, Llorca, Riera (2012): decentralised PI control of an ethanol steam reformer."""

    name = "garcia2012"
    title = "García et al. (2012): decentralised PI control of an ethanol steam reformer"
    causes = comparison.CAUSES

    @property
    def setup(self) -> Setup:
        return QUICK if self.quick else FULL

    def cases(self, params) -> tuple[Computation, ...]:
        """The steps of the study in order (module docstring); each reads the results of those before it."""
        s = self.setup
        return (
            Computation("model", lambda runs, p: context(p), "steady state, gain matrix, the 30 pairings"),
            Computation("controllability", lambda runs, p: controllability.analyse(runs["model"])),
            Computation("open-loop steps", self._open_loop, "open-loop steps (pure delay, FOPDT fits)"),
            Computation("tuning", lambda runs, p: {k: tn.tune(runs["model"], k, runs["open-loop steps"][1])
                                                   for k in s.structures}),
            Computation("optimised", self._optimise, "optimisation tuner (ISE + λ·effort, Nelder-Mead from SIMC)"),
            Computation("reachability", lambda runs, p: reachability.targets(runs["model"], runs["controllability"].G),
                        "reachability of the published targets"),
            Computation("closed loops", self._closed_loops, "closed loops: published and tuned gains, disturbances"),
            Computation("operating points", self._operating_points, "structure 1 from OP1-OP4"),
        )

    def _open_loop(self, runs, params):
        """The +10 % F_E step (alone: it compiles the loop the +1 % steps reuse), then the +1 % steps two at a
        time: ``(the +10 % step, {input: its +1 % step})``."""
        ctx, s = runs["model"], self.setup
        delay = run_all([tn.delay_case(ctx, s.open_loop)])[tn.DELAY_CASE]
        steps = run_all(tn.step_cases(ctx, s.step_inputs(), s.open_loop))
        return (tn.step_of(delay.trajectory, 0.10),
                {n: tn.step_of(steps[f"step {n} +1 %"].trajectory, 0.01) for n in s.step_inputs()})

    def _optimise(self, runs, params) -> dict:
        ctx, s, tuning = runs["model"], self.setup, runs["tuning"]
        # the five structures share one compiled loop (pairing.PairingPI): compile it once here, before two
        # threads would both miss the cache and compile it twice
        opt.cost(ctx, s.structures[0], tuning[s.structures[0]].gains)
        with ThreadPoolExecutor(max_workers=2) as pool:
            out = pool.map(lambda k: opt.optimise(ctx, k, tuning[k].gains, s.evaluations), s.structures)
            return dict(zip(s.structures, out, strict=True))

    def _closed_loops(self, runs, params) -> dict:
        """Each structure's set-point tests (Table 3, SIMC, optimised gains) and disturbance test (SIMC)."""
        ctx, s, tuning, optimised = runs["model"], self.setup, runs["tuning"], runs["optimised"]
        cases = []
        for k in s.structures:
            sc = s.scenario(k)
            gains = (ref.gains(params, k), tuning[k].gains, optimised[k].gains)
            cases += [setpoint.case(ctx, k, label, g, sc) for label, g in zip(setpoint.GAIN_SETS, gains, strict=True)]
            cases.append(disturbance.case(ctx, k, tuning[k].gains, sc["duration"]))
        return run_all(cases)

    def _operating_points(self, runs, params) -> dict:
        ctx, s = runs["model"], self.setup
        return run_all(operating_points.case(ctx, label, s.scenario(1)) for label in list(operating_points.OPS)[:s.ops])

    def analyse(self, runs, params) -> Results:
        """The typed results of the steps (``runs``: step name → its result)."""
        ctx, s = runs["model"], self.setup
        return Results(s, params, ctx.y0, ctx.u0, runs["controllability"],
                       tn.pure_delay(ctx, runs["open-loop steps"][0]), runs["tuning"], runs["optimised"],
                       runs["reachability"], self._tests(ctx, runs["closed loops"], runs["operating points"]))

    def _tests(self, ctx, closed_runs, op_runs) -> Tests:
        """The set-point, disturbance and operating-point tests measured from their runs (case name → CaseRun)."""
        s = self.setup
        closed, dist, traj, wall = {}, {}, {}, {}
        for k in s.structures:
            sc = s.scenario(k)
            named = {label: closed_runs[f"setpoint S{k} {label}"] for label in setpoint.GAIN_SETS}
            closed[k] = StructureTests(*(setpoint.measure(ctx, r.trajectory, k, sc, r.case.gains)
                                         for r in named.values()))
            traj[k] = {label: named[label].trajectory for label in setpoint.GAIN_SETS[:2]}
            wall[k] = named["h2loop optimised"].wall_s
            dist[k] = disturbance.measure(closed_runs[f"disturbance S{k}"].trajectory, k, sc["duration"])
        ops, op_traj = {}, {"nominal": traj[1]["Table 3"]}
        for label in list(operating_points.OPS)[:s.ops]:
            op_traj[label] = op_runs[f"op {label}"].trajectory
            ops[label] = operating_points.measure_op(ctx, op_traj[label], label, s.scenario(1))
        ops["nominal"] = closed[1].table3
        return Tests(closed, dist, ops, traj, op_traj, wall)

    def values(self, results, params):
        return comparison.values(results)

    def compare(self, results, params):
        """The published numbers beside their values, with what the run found about them, and h2loop's rows
        of Table 1's indices (:func:`.comparison.rows`)."""
        return comparison.rows(self.published(), results)

    def figures(self, results, folder):
        return figures.write_figures(results, folder)

    def report(self, results, rows, figs):
        return report.build(self, results, rows, figs, claims.claims(results))

    def summary(self, results) -> dict:
        """``summary.json``: every result (:func:`.summary.summary`)."""
        return summary(results, claims.claims(results))

    def settings(self, params):
        solver = (f"{SOLVER.method} (rtol {SOLVER.rtol:g}, atol {SOLVER.atol:g}; structure 5's closed loops "
                  f"{SOLVER_BY_STRUCTURE[5].method}), PI sample time 1 s")
        return {"parameter set": params.name, "solver": solver, "nodes per stage": int(params["plant.nodes"]),
                "quick": self.quick}

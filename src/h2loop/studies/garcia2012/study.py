"""The García et al. (2012) study: its cases run by section of the paper, measured, compared and reported.

The study runs in stages, because the later cases need what the earlier ones found: the pairing analysis and
the open-loop steps (section 3) give the tuned gains, which the optimisation tuner refines, and the
set-point and disturbance tests run with them. :meth:`Garcia2012.cases` declares the cases the parameter set
alone defines (the open-loop steps, the set-point tests with Table 3's gains, the operating points);
:meth:`Garcia2012.tuned_cases` those of the tuned gains. Independent runs go two at a time on two threads (JAX
releases the GIL while compiled code runs; the runs are independent, so the numbers do not depend on the
order).
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

from ...systems import reformer as ref
from ..base import Study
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
from .cases import FULL, QUICK, Setup, run
from .model import SOLVER, context
from .results import Results, StructureTests, Tests
from .summary import summary

__all__ = ["Garcia2012"]


def _each(fn, items) -> dict:
    """``{item: fn(item)}``, two at a time on two threads, in the items' order."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(zip(items, pool.map(fn, items), strict=True))


class Garcia2012(Study):
    """García, Serra, Llorca, Riera (2012): decentralised PI control of an ethanol steam reformer."""

    name = "garcia2012"
    title = "García et al. (2012): decentralised PI control of an ethanol steam reformer"
    causes = comparison.CAUSES

    def __init__(self, quick: bool = False):
        super().__init__(quick)
        self._contexts: dict = {}

    @property
    def setup(self) -> Setup:
        return QUICK if self.quick else FULL

    def context(self, params):
        """The study's :class:`~.model.Context` of ``params`` (built once)."""
        if id(params) not in self._contexts:
            self._contexts[id(params)] = (params, context(params))
        return self._contexts[id(params)][1]

    def system(self, params):
        """The reformer under the decentralised PI of ``controller.structure`` (:func:`h2loop.systems.reformer.build`);
        each case of the study brings its own (:class:`~.cases.LoopCase`)."""
        return ref.build(params)

    def cases(self, params) -> tuple:
        """The cases the parameter set alone defines: the pure-delay step, the +1 % steps of the tuning, the
        set-point tests with Table 3's gains and structure 1 from the operating points."""
        ctx, s = self.context(params), self.setup
        out = [tn.delay_case(ctx, s.open_loop), *tn.step_cases(ctx, s.step_inputs(), s.open_loop)]
        out += [setpoint.case(ctx, k, "Table 3", ref.gains(params, k), s.scenario(k)) for k in s.structures]
        out += [operating_points.case(ctx, label, s.scenario(1)) for label in list(operating_points.OPS)[:s.ops]]
        return tuple(out)

    def tuned_cases(self, params, tuning, optimised) -> tuple:
        """The cases of h2loop's gains: the set-point tests with the SIMC and the optimised gains and the
        disturbance tests (SIMC gains)."""
        ctx, s, out = self.context(params), self.setup, []
        for k in s.structures:
            out += [setpoint.case(ctx, k, "h2loop SIMC", tuning[k].gains, s.scenario(k)),
                    setpoint.case(ctx, k, "h2loop optimised", optimised[k].gains, s.scenario(k))]
        out += [disturbance.case(ctx, k, tuning[k].gains, s.scenario(k)["duration"]) for k in s.structures]
        return tuple(out)

    def _run_all(self, cases) -> dict:
        """``{case name: (trajectory, wall time [s], case)}``."""
        def one(case):
            t0 = time.perf_counter()
            return run(case), time.perf_counter() - t0, case

        with ThreadPoolExecutor(max_workers=2) as pool:
            return {c.name: v for c, v in zip(cases, pool.map(one, cases), strict=True)}

    def run(self, progress=None, folder=None):
        """Run the stages (module docstring): ``(results, parameter set)``."""
        say = progress or (lambda step: None)
        params, s = self.parameters(), self.setup
        say("steady state, gain matrix, the 30 pairings")
        ctx = self.context(params)
        ctrl = controllability.analyse(ctx)
        say("open-loop steps (pure delay, FOPDT fits)")
        first = self.cases(params)
        runs = self._run_all(first)
        steps = {n: tn.step_of(runs[f"step {n} +1 %"][0], 0.01) for n in s.step_inputs()}
        tuning = {k: tn.tune(ctx, k, steps) for k in s.structures}
        say("optimisation tuner (ISE + λ·effort, Nelder-Mead from SIMC)")
        opt.cost(ctx, s.structures[0], tuning[s.structures[0]].gains)  # compile the shared loop once
        optimised = _each(lambda k: opt.optimise(ctx, k, tuning[k].gains, s.evaluations), s.structures)
        say("reachability of the published targets")
        reach = reachability.targets(ctx, ctrl.G)
        say("closed loops: published and tuned gains, disturbances")
        runs |= self._run_all(self.tuned_cases(params, tuning, optimised))
        t2 = tn.pure_delay(ctx, tn.step_of(runs[tn.DELAY_CASE][0], 0.10))
        results = Results(s, params, ctx.y0, ctx.u0, ctrl, t2, tuning, optimised, reach, self.analyse(runs, params))
        return results, params

    def analyse(self, runs, params) -> Tests:
        """The set-point, disturbance and operating-point tests measured from ``runs`` (case name →
        (trajectory, wall time, case))."""
        ctx, s = self.context(params), self.setup
        closed, dist, traj, wall = {}, {}, {}, {}
        for k in s.structures:
            sc = s.scenario(k)
            tests = []
            for label in setpoint.GAIN_SETS:
                tr, _, case = runs[f"setpoint S{k} {label}"]
                tests.append(setpoint.measure(ctx, tr, k, sc, case.gains))
            closed[k] = StructureTests(*tests)
            traj[k] = {label: runs[f"setpoint S{k} {label}"][0] for label in setpoint.GAIN_SETS[:2]}
            wall[k] = runs[f"setpoint S{k} h2loop optimised"][1]
            dist[k] = disturbance.measure(runs[f"disturbance S{k}"][0], k, sc["duration"])
        ops, op_traj = {}, {"nominal": traj[1]["Table 3"]}
        for label in list(operating_points.OPS)[:s.ops]:
            op_traj[label] = runs[f"op {label}"][0]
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

    def settings(self, params):
        return {"parameter set": params.name, "solver": f"{SOLVER.method} (rtol {SOLVER.rtol:g}, atol "
                f"{SOLVER.atol:g}), PI sample time 1 s", "nodes per stage": self.context(params).plant.nodes,
                "quick": self.quick}

    def summary(self, results) -> dict:
        """``summary.json``: every result (:func:`.summary.summary`)."""
        return summary(results, claims.claims(results))

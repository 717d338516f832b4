"""The runs of Maghfiroh et al. (2020): the paper's five hardware tests, each with the three controllers, and
the ISE-versus-energy sweep beyond the paper.

Tests (Section 3): no-load 100/200 rpm (Table 1, Fig. 5); loaded 100/200 rpm with staged loads of 2, 2.75 and
3 kg (Table 2, Fig. 6); speed variation 70 → 120 → 200 rpm (Table 3, Fig. 7). Every test lasts 60 s (assumed;
the paper does not print it); the reference starts at t = 0, loads are added at 25, 35 and 45 s, the speed
variation switches at 20 and 40 s. Each test and controller is one case (``"nl100/pid"``); the sweep's three
families are one case each (``"pareto/lqr"``), their designs one vmapped batch (:mod:`.pareto`).
"""

from __future__ import annotations

from ...core.scenario import Scenario, SolverOptions
from ...core.signal import Steps
from ...systems.conveyor import REFERENCE, build
from ..case import Case
from . import pareto

__all__ = ["TESTS", "KINDS", "LOAD_TIMES", "DURATION", "scenario", "cases", "sweep_sizes"]

KINDS = ("pid", "fuzzy_pid", "lqr")
LOAD_TIMES = [0.0, 25.0, 35.0, 45.0]
TESTS = {  # name: (reference times, values, load values, table, figure)
    "nl100": ([0.0, 20.0, 40.0], [100.0] * 3, [0.0] * 4, "Table 1", "Fig. 5"),
    "nl200": ([0.0, 20.0, 40.0], [200.0] * 3, [0.0] * 4, "Table 1", "Fig. 5"),
    "ld100": ([0.0, 20.0, 40.0], [100.0] * 3, [0.0, 2.0, 2.75, 3.0], "Table 2", "Fig. 6"),
    "ld200": ([0.0, 20.0, 40.0], [200.0] * 3, [0.0, 2.0, 2.75, 3.0], "Table 2", "Fig. 6"),
    "var": ([0.0, 20.0, 40.0], [70.0, 120.0, 200.0], [0.0] * 4, "Table 3", "Fig. 7"),
}
DURATION = 60.0


def scenario(test: str, duration: float = DURATION) -> Scenario:
    """The scenario of one test (same signal structure for all, so each controller compiles once)."""
    times, values, loads, *_ = TESTS[test]
    return Scenario(duration, {REFERENCE: Steps(times, values), "load mass": Steps(LOAD_TIMES, loads)},
                    solver=SolverOptions("rk4", step=0.5), log_interval=0.5)


def sweep_sizes(quick: bool) -> tuple[int, int, int]:
    """Grid sides of the sweep: PID Kp × Ki, LQR q1 × q2, fuzzy-PID scalings (cubed)."""
    return (4, 4, 3) if quick else (30, 20, 22)


def cases(params, quick: bool) -> tuple[Case, ...]:
    """Every test with every controller, then the sweep's three families on the speed-variation test."""
    out = []
    for test, (*_, table, _fig) in TESTS.items():
        for i, kind in enumerate(KINDS):
            out.append(Case(f"{test}/{kind}", scenario(test), overrides={"controller.type": kind},
                            section=f"{table} {test}: PID, fuzzy-PID, LQR" if i == 0 else ""))
    n_pid, n_lqr, n_fuzzy = sweep_sizes(quick)
    base = {k: build(params.with_overrides({"controller.type": k})).controllers[0].params
            for k in ("pid", "lqr", "fuzzy_pid")}
    families = {"pid": pareto.pid_designs(base["pid"], n_pid), "lqr": pareto.lqr_designs(base["lqr"], n_lqr),
                "fuzzy_pid": pareto.fuzzy_designs(base["fuzzy_pid"], n_fuzzy)}
    for i, (kind, (designs, grid)) in enumerate(families.items()):
        out.append(Case(f"pareto/{kind}", scenario("var"), labels=tuple(", ".join(f"{v:.4g}" for v in g)
                                                                         for g in grid),
                        overrides={"controller.type": kind}, controller_params=designs,
                        section="Pareto front over PID gains, LQR weights and fuzzy scalings" if i == 0 else ""))
    return tuple(out)

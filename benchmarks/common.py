"""Timing helpers shared by the benchmarks: compile time apart from run time, best of several runs."""

from __future__ import annotations

import time


def timed(fn, repeat: int = 3, clock=time.perf_counter):
    """Call ``fn`` once (compile + run), then ``repeat`` times; return ``(first_s, best_s, result)`` by ``clock``
    (wall time; ``time.process_time`` for CPU time when the machine is shared)."""
    t0 = clock()
    result = fn()
    first = clock() - t0
    best = float("inf")
    for _ in range(repeat):
        t0 = clock()
        result = fn()
        best = min(best, clock() - t0)
    return first, best, result


def record(workload, implementation, wall_s, compile_s=None, designs=1, **extra):
    """One row of ``benchmarks/results.json``."""
    return {"workload": workload, "implementation": implementation, "wall_s": wall_s,
            "compile_s": compile_s, "designs_per_s": designs / wall_s if wall_s else None, **extra}


def print_table(records):
    """Print records as an aligned table."""
    print(f"{'workload':44s} {'implementation':28s} {'wall [s]':>10s} {'compile [s]':>11s} {'designs/s':>11s}")
    for r in records:
        c = "" if r.get("compile_s") is None else f"{r['compile_s']:.3f}"
        d = "" if r.get("designs_per_s") is None else f"{r['designs_per_s']:.4g}"
        print(f"{r['workload']:44s} {r['implementation']:28s} {r['wall_s']:10.4f} {c:>11s} {d:>11s}")

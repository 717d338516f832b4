"""``python -m benchmarks`` (``make bench``): every workload with its baseline, one table, results.json.

Each ``benchmarks/bench_*.py`` module has ``main()`` returning records ``{workload, implementation, wall_s,
compile_s, designs_per_s, ...}``; their baselines (scipy, scikit-fuzzy, numpy) run in the same process.
"""

from __future__ import annotations

import importlib
import json
import platform
import sys
import time
from pathlib import Path

from .common import print_table

HERE = Path(__file__).parent


def main(argv=None) -> int:
    names = sorted(p.stem for p in HERE.glob("bench_*.py"))
    only = (argv if argv is not None else sys.argv[1:])
    if only:
        names = [n for n in names if any(o in n for o in only)]
    records = []
    for name in names:
        print(f"\n== {name}")
        t0 = time.perf_counter()
        recs = importlib.import_module(f"benchmarks.{name}").main() or []
        for r in recs:
            r.setdefault("benchmark", name)
        records += recs
        print(f"({name}: {time.perf_counter() - t0:.1f} s)")
    print("\n== all workloads")
    print_table(records)
    import h2loop

    out = {"h2loop": h2loop.__version__, "python": platform.python_version(), "machine": platform.machine(),
           "records": records}
    (HERE / "results.json").write_text(json.dumps(out, indent=2, default=float) + "\n")
    print(f"\nwrote {HERE / 'results.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

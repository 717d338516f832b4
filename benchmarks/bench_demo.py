"""The main job: ``h2loop demo`` (the seed studies in full, h2loop's own studies in their reduced form:
``h2loop.cli.reproduce.demo_modes``) with an empty compilation cache, as a user's first run.

Workload: ``h2loop demo --out DIR`` (its studies side by side in one worker process per core, the default
``--jobs``) as a subprocess with ``H2LOOP_CACHE_DIR`` pointing at a fresh, empty
folder (every loop compiled in this run), then the same command again with that cache now warm (the second
run of a user; compile time mostly replaced by cache loads): the difference is what compilation costs. Each
run's CPU time (user + system of the child) is recorded beside its wall time, and each study's wall time comes
from the command's own report lines. With ``H2LOOP_BENCH_DEMO_STUDIES=1`` every study also runs alone
(``h2loop reproduce NAME``, its own empty cache), which gives each study's CPU time. The load average is
recorded beside the figures: on a shared machine wall times move with it, CPU times much less.

Target (issue 15): <= 90 s wall with an empty cache on a 2-core machine.
"""

from __future__ import annotations

import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:
    from .common import print_table, record
except ImportError:  # run as a script
    from common import print_table, record

ROOT = Path(__file__).resolve().parent.parent


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _h2loop(args, env) -> tuple[float, float, dict, str]:
    """Wall [s], CPU [s], per-study wall [s] (from the report lines) and the load average around the run."""
    load0 = os.getloadavg()[0]
    c0, t0 = _cpu_children(), time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "h2loop.cli.main", *args], env=env, cwd=ROOT, check=True,
                       capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, _cpu_children() - c0
    studies = {m.group(1): float(m.group(2)) for m in re.finditer(r"(\w+) in ([0-9.]+) s", p.stdout)}
    return wall, cpu, studies, f"{load0:.2f}-{os.getloadavg()[0]:.2f}"


def _env(cache: Path) -> dict:
    env = dict(os.environ, H2LOOP_CACHE_DIR=str(cache))
    src = str(ROOT / "src")
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def main():
    from h2loop.cli.reproduce import default_jobs
    from h2loop.studies import STUDIES

    recs = []
    with tempfile.TemporaryDirectory(prefix="h2loop-bench-demo-") as tmp:
        env = _env(Path(tmp) / "cache" / "jax")
        for label in ("empty compile cache", "warm compile cache (baseline: no compilation)"):
            wall, cpu, studies, load = _h2loop(["demo", "--out", str(Path(tmp) / "out")], env)
            recs.append(record("h2loop demo (all studies)", label, wall, cpu_s=cpu, load=load, studies_s=studies,
                               jobs=default_jobs()))
        if os.environ.get("H2LOOP_BENCH_DEMO_STUDIES") == "1":
            for name in STUDIES:
                wall, cpu, _, load = _h2loop(["reproduce", name, "--out", str(Path(tmp) / name)],
                                             _env(Path(tmp) / f"cache_{name}" / "jax"))
                recs.append(record(f"h2loop reproduce {name}", "empty compile cache", wall, cpu_s=cpu, load=load))
    print_table(recs)
    cold, warm = recs[:2]
    print(f"h2loop demo ({cold['jobs']} worker processes): {cold['wall_s']:.0f} s wall, {cold['cpu_s']:.0f} s CPU "
          f"with an empty cache (load "
          f"{cold['load']}); {warm['wall_s']:.0f} s wall, {warm['cpu_s']:.0f} s CPU warm (load {warm['load']}); "
          f"per study (empty cache, wall): {cold['studies_s']}")
    for r in recs[2:]:
        print(f"{r['workload']}: {r['wall_s']:.0f} s wall, {r['cpu_s']:.0f} s CPU (load {r['load']})")
    return recs


if __name__ == "__main__":
    main()

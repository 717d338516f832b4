"""Sweep throughput at scale: designs/s and peak memory for 1,000 / 10,000 / 100,000 bicycle designs.

Each size runs in a fresh process (``h2loop sweep`` on random samples of cells × hydrogen pressure, flat road,
no speed control) so that its peak resident memory (``ru_maxrss``) is its own; memory must stay bounded by the
chunk, not grow with the number of designs. The horizon defaults to 12 s (a tenth of the spec's 120 s) so the
100,000-design run fits in minutes; set ``H2LOOP_BENCH_HORIZON=120`` for the spec's horizon. The Dask row runs
the 10,000-design sweep on a 2-worker LocalCluster. Baseline in the same process: the local backend with one
thread.

Run: ``python -m benchmarks.bench_sweep`` (``H2LOOP_BENCH_SIZES=1000,10000`` to choose sizes).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from .common import print_table, record

ROOT = Path(__file__).resolve().parents[1]
CHILD = r"""
import json, resource, sys, time
from h2loop.sweep import load_sweep, run_sweep
spec = load_sweep(sys.argv[1])
t0 = time.perf_counter()
rep = run_sweep(spec, sys.argv[2], backend=sys.argv[3], workers=int(sys.argv[4]) or None, progress=False)
print(json.dumps({"wall_s": time.perf_counter() - t0, "computed": rep.computed, "failed": rep.failed,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def _sweep_file(folder: Path, n: int, horizon: float, chunk: int) -> Path:
    p = folder / f"sweep_{n}.toml"
    p.write_text(f'scenario = "{ROOT / "scenarios" / "hung2020_flat.toml"}"\nmethod = "random"\n'
                 f"samples = {n}\nseed = 1\nchunk_size = {chunk}\n"
                 f'[set]\n"simulation.duration" = {horizon}\n'
                 '[vary."plant.stack.cells"]\nlow = 10.0\nhigh = 40.0\n'
                 '[vary."plant.stack.fuel_pressure"]\nlow = 1.0\nhigh = 3.5\n'
                 '[keep]\nmetrics = ["final distance [m]", "max speed [m/s]", "final hydrogen used [mol]"]\n')
    return p


def _run(path, out, backend="local", workers=0):
    r = subprocess.run([sys.executable, "-c", CHILD, str(path), str(out), backend, str(workers)],
                       capture_output=True, text=True, env=os.environ | {"H2LOOP_CACHE_DIR": "off"})
    if r.returncode:
        raise RuntimeError(r.stderr[-2000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


def main():
    horizon = float(os.environ.get("H2LOOP_BENCH_HORIZON", "12"))
    sizes = [int(s) for s in os.environ.get("H2LOOP_BENCH_SIZES", "1000,10000,100000").split(",")]
    chunk = int(os.environ.get("H2LOOP_BENCH_CHUNK", "500"))
    recs = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for n in sizes:
            path = _sweep_file(tmp, n, horizon, chunk)
            res = _run(path, tmp / f"out_{n}")
            recs.append(record(f"bicycle sweep, {n} designs, {horizon:g} s", "h2loop local (2 threads)",
                               res["wall_s"], designs=res["computed"], peak_rss_mb=res["peak_rss_mb"]))
        n0 = sizes[0]
        res = _run(_sweep_file(tmp, n0, horizon, chunk), tmp / "out_1t", workers=1)
        recs.append(record(f"bicycle sweep, {n0} designs, {horizon:g} s", "h2loop local (1 thread)",
                           res["wall_s"], designs=res["computed"], peak_rss_mb=res["peak_rss_mb"]))
        nd = 10000 if 10000 in sizes else n0
        res = _run(_sweep_file(tmp, nd, horizon, chunk), tmp / "out_dask", backend="dask", workers=2)
        recs.append(record(f"bicycle sweep, {nd} designs, {horizon:g} s", "h2loop dask LocalCluster(2)",
                           res["wall_s"], designs=res["computed"], peak_rss_mb=res["peak_rss_mb"]))
    print_table(recs)
    for r in recs:
        print(f"{r['workload']:40s} {r['implementation']:30s} peak RSS {r['peak_rss_mb']:.0f} MB")
    return recs


if __name__ == "__main__":
    main()

"""Start-up: a small ``h2loop run`` as a whole process against the bare JAX import + one jit.

Workload: ``h2loop run scenarios/first_order_pi.toml --out DIR`` (a 40 s PI loop, 401 logged samples; the four
result files written), timed as a subprocess from launch to exit. Baseline, in the same run:
``python -c "import jax; jax.jit(lambda x: x + 1)(1.0)"``, the least any JAX program pays, in the environment
as it is (no compilation cache configured). h2loop with its persistent compilation cache warm (one untimed run of
each first), alternated so that the
machine's load hits both alike; the median of ``repeat`` runs each, and the load average beside them. Each
run's CPU time (user + system, from the child's resource usage) is recorded beside its wall time: on a shared
machine the CPU-time ratio is the steadier figure.

Target (issue 15): h2loop run <= 1.3x the baseline.
"""

from __future__ import annotations

import os
import resource
import statistics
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
BASELINE = "import jax; jax.jit(lambda x: x + 1)(1.0)"


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _time(cmd, env) -> tuple[float, float]:
    """Wall and CPU time [s] of ``cmd`` as a child process."""
    c0, t0 = _cpu_children(), time.perf_counter()
    subprocess.run(cmd, env=env, cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    return time.perf_counter() - t0, _cpu_children() - c0


def main(repeat: int = 5):
    with tempfile.TemporaryDirectory(prefix="h2loop-bench-startup-") as tmp:
        env = dict(os.environ, H2LOOP_CACHE_DIR=str(Path(tmp) / "cache"))
        src = str(ROOT / "src")
        env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        bare_env = {k: v for k, v in os.environ.items() if k != "JAX_COMPILATION_CACHE_DIR"}
        run = [sys.executable, "-m", "h2loop.cli.main", "run", "scenarios/first_order_pi.toml", "--out",
               str(Path(tmp) / "out")]
        bare = [sys.executable, "-c", BASELINE]
        _time(run, env), _time(bare, bare_env)  # warm the compilation cache and the file system
        load0 = os.getloadavg()[0]
        t_run, t_bare = [], []
        for _ in range(repeat):
            t_bare.append(_time(bare, bare_env))
            t_run.append(_time(run, env))
        load1 = os.getloadavg()[0]
    (m_run, c_run), (m_bare, c_bare) = ([statistics.median(x) for x in zip(*t, strict=True)]
                                         for t in (t_run, t_bare))
    load = f"{load0:.2f}-{load1:.2f}"
    recs = [
        record("start-up: h2loop run first_order_pi (process)", "h2loop run", m_run, ratio=m_run / m_bare,
               cpu_s=c_run, cpu_ratio=c_run / c_bare, runs_s=t_run, load=load),
        record("start-up: h2loop run first_order_pi (process)", "import jax + jit (baseline)", m_bare,
               cpu_s=c_bare, runs_s=t_bare, load=load),
    ]
    print_table(recs)
    print(f"h2loop run {m_run:.2f} s wall, {c_run:.2f} s CPU; bare JAX {m_bare:.2f} s wall, {c_bare:.2f} s CPU "
          f"(medians of {repeat}): {m_run / m_bare:.2f}x wall, {c_run / c_bare:.2f}x CPU; load average {load}")
    return recs


if __name__ == "__main__":
    main()

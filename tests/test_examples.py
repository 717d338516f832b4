"""Every script in examples/ runs to completion (PyBaMM runs its examples in its tests too).

Oracle: the facts each example prints, checked against the reference specs where they state them (the stack's
open-circuit voltage and 48 % nominal point; the reformer's RGA and condition numbers), and its exit status.
"""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
# shorter horizons where an example takes a duration argument (the full ones run by hand)
ARGS = {"sweep_1000_designs.py": ["5"]}
EXPECT = {"polarization_curve.py": ["OCV 0.983 V/cell", "efficiency 48.0 %"],
          "sweep_1000_designs.py": ["1000 designs: 1000 computed"],
          # reformer spec section 11: structure 1 lambda11 0.787, CN 5.74; structure 4 CN 928
          "rga_table.py": ["0.787", "5.74", "928.07"],
          "pid_vs_lqr.py": ["pid", "lqr", "fuzzy_pid"],
          # synthetic data from known values: each must lie inside its 95 % interval
          "fit_coast_down.py": ["converged", "truth 0.42 (inside)", "truth 0.0068 (inside)"],
          "fit_polarisation.py": ["converged", "truth 3e-06 (inside)", "truth 0.12 (inside)", "truth 1.6 (inside)"],
          # eq. (1) of seed 001: DC gain 1 / (1 - 0.9 - 0.04) = 16.67 rpm/V, dominant pole -> 8.43 s
          "fit_conveyor_step.py": ["converged", "DC gain 16.67 rpm/V, time constant 8.43 s", "fitted to its step"],
          # every published number of Figs. 4-10 and Table 2's nominal efficiency (26 in
          # studies/data/hung2020_published.toml), for hung2020 and hung2020_fit
          "fit_hung2020.py": ["26 published numbers compared", "nominal stack efficiency"]}


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(path, tmp_path):
    r = subprocess.run([sys.executable, str(path), str(tmp_path), *ARGS.get(path.name, [])],
                       capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    for text in EXPECT.get(path.name, []):
        assert text in r.stdout, r.stdout

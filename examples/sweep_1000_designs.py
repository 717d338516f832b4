"""A 1000-design sweep of the fuel-cell bicycle: 40 cell counts × 25 hydrogen pressures, as one command would.

Run: ``python examples/sweep_1000_designs.py [OUT_DIR] [DURATION_S]`` (default 120 s, the spec's horizon).
Prints the designs per second, the best designs by distance, and writes a heat map of the distance over the
grid. Running it again finds every design done and recomputes nothing.
"""

import sys
from pathlib import Path

from h2loop.plot.sweep import heatmap
from h2loop.sweep import best_designs, load_sweep, read_results, run_sweep

ROOT = Path(__file__).resolve().parents[1]
out = Path(sys.argv[1] if len(sys.argv) > 1 else "out") / "cells_pressure"
overrides = {"set": {"simulation.duration": float(sys.argv[2])}} if len(sys.argv) > 2 else {}

spec = load_sweep(ROOT / "sweeps" / "hung2020_cells_pressure.toml", overrides)
report = run_sweep(spec, out, progress=False)
print(f"{report.total} designs: {report.computed} computed, {report.skipped} already done, "
      f"{report.failed} failed, in {report.wall_s:.1f} s ({report.designs_per_s:.0f} designs/s)")
print(best_designs(out, "final distance [m]", n=5, maximize=True).to_string(index=False))
path = heatmap(read_results(out), "plant.stack.cells", "plant.stack.fuel_pressure", "final distance [m]",
               out / "distance.png")
print(f"wrote {path}")

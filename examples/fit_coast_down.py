"""Fit drag area and rolling coefficient to a coast-down speed trace (``h2loop fit``).

Run: ``python examples/fit_coast_down.py [OUT_DIR] [--make-data]``. The measurement
(``examples/fit/coast_down.csv``) is synthetic, so that the answer is known: the coast-down scenario simulated
with C_d A = 0.42 m² and C_r = 0.0068, sampled every 0.5 s, plus Gaussian noise of 0.03 m/s (seed 1);
``--make-data`` writes it again. The fit starts far away (0.8 m², 0.003) and must find both inside their 95 %
intervals.
"""

import sys
from pathlib import Path

import numpy as np

import h2loop

HERE = Path(__file__).resolve().parent / "fit"
TRUTH = {"plant.bike.drag_area": 0.42, "plant.bike.rolling_coefficient": 0.0068}


def make_data(path):
    import pandas as pd

    from h2loop.io.scenario_file import load_scenario
    from h2loop.run import prepare

    system, scenario = prepare(load_scenario(HERE / "coast_down.toml"))
    pp, cps = system.values_for(TRUTH)
    traj = h2loop.simulate(system.plant, system.controllers, scenario, plant_params=pp, controller_params=cps)
    t, v = traj.t[::5], traj["speed [m/s]"][::5]
    v = v + 0.03 * np.random.default_rng(1).standard_normal(t.size)
    pd.DataFrame({"time [s]": t, "speed [m/s]": np.round(v, 4)}).to_csv(path, index=False)


args = [a for a in sys.argv[1:] if not a.startswith("--")]
out = Path(args[0] if args else "out")
if "--make-data" in sys.argv:
    make_data(HERE / "coast_down.csv")
res = h2loop.fit(HERE / "coast_down_fit.toml", out=out / "coast_down_fit")
print(f"{res.status} after {res.iterations} iterations, cost {res.cost:.4g}")
for key, truth in TRUTH.items():
    lo, hi = res.ci95[res.keys.index(key)]
    inside = "inside" if lo < truth < hi else "OUTSIDE"
    print(f"{key}: fitted {res[key]:.5g}, 95 % CI [{lo:.5g}, {hi:.5g}], truth {truth:g} ({inside})")
print(f"correlation {res.correlation[0, 1]:+.3f}; wrote {out / 'coast_down_fit'}")

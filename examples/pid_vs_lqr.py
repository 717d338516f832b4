"""PID, LQR and the hybrid fuzzy-PID on seed 001's conveyor: one scenario file, three controllers.

Run: ``python examples/pid_vs_lqr.py [OUT_DIR]`` — prints settling time, overshoot, energy and ISE of each
controller in the no-load 100 rpm test (Table 1) and writes ``pid_vs_lqr.png`` with the three speed curves.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from h2loop.io import load_scenario  # noqa: E402
from h2loop.run import run_spec  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
fig, ax = plt.subplots(figsize=(7, 4))
results = {}
for kind in ("pid", "lqr", "fuzzy_pid"):
    spec = load_scenario(ROOT / "scenarios" / "maghfiroh2020_noload_100.toml", {"controller.type": kind})
    system, traj, summary = run_spec(spec)
    m = results[kind] = summary["metrics"]
    ax.plot(traj.t, traj["speed [rpm]"], label=kind)
print(f"{'controller':10s} {'SettlingTime [s]':>17s} {'Overshoot [%]':>14s} {'Energy [J]':>11s} {'ISE':>10s}"
      f" {'energy vs PID':>14s}")
for kind, m in results.items():
    rel = 100 * (m["Energy"] / results["pid"]["Energy"] - 1)
    print(f"{kind:10s} {m['SettlingTime']:17.1f} {m['Overshoot']:14.2f} {m['Energy']:11.1f} {m['ISE']:10.0f}"
          f" {rel:+13.1f} %")
ax.set(xlabel="time [s]", ylabel="speed [rpm]", title="no-load test, 100 rpm")
ax.grid(alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(out / "pid_vs_lqr.png", dpi=110)
print(f"wrote {out / 'pid_vs_lqr.png'}")

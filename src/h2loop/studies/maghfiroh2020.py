"""Seed 001 as code: Maghfiroh et al. (2020), PID vs LQR vs hybrid fuzzy-PID on a DC-motor conveyor.

Runs the paper's five hardware tests in simulation (no-load 100/200 rpm: Table 1, Fig. 5; loaded 100/200 rpm
with staged loads of 2, 2.75, 3 kg: Table 2, Fig. 6; speed variation 70 → 120 → 200 rpm: Table 3, Fig. 7),
derives Table 4 (fuzzy-PID against PID), checks the paper's claims, finds the LQR weights of the published
gain, and adds the ISE-versus-energy Pareto front over PID gains, LQR weights and fuzzy scalings.

Every test lasts 60 s (assumed; the paper does not print it). The reference starts at t = 0; loads are added
at 25, 35 and 45 s; the speed variation switches at 20 and 40 s. Energy is the plant's ∫u·i dt [J]; ISE is
∫e² dt [rpm² s] and, for comparison with the paper's magnitudes, also Σ e_k² over the 0.5 s samples.
"""

from __future__ import annotations

import time

import numpy as np

from ..analysis.metrics import iae, ise, itae, step_info
from ..controllers.lqr import lqr
from ..core.scenario import Scenario, SolverOptions
from ..core.signal import Steps
from ..io.atomic import write_text
from ..io.results import write_json
from ..models.conveyor import IDENTIFIED_A, IDENTIFIED_B
from ..sim import simulate
from ..systems.conveyor import REFERENCE, build
from . import maghfiroh2020_pareto as pareto
from .comparison import Row, fmt_number, load_published, markdown_table, write_comparison
from .maghfiroh2020_figures import FIGURES, figure_profiles
from .maghfiroh2020_report import CAUSES, cause_of, report_text
from .start import begin

STUDY = "maghfiroh2020"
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


def metrics(traj, test: str) -> dict:
    """Energy, ISE (integral and per-sample sum), IAE, ITAE and step_info / loading overshoot."""
    t, y, r = traj.t, traj["speed [rpm]"], traj[REFERENCE]
    e = r - y
    out = {"Energy": float(traj["energy [J]"][-1] - traj["energy [J]"][0]), "ISE": ise(t, e),
           "ISE per sample": float(np.sum(e[:-1] ** 2)), "IAE": iae(t, e), "ITAE": itae(t, e)}
    changes = np.nonzero(np.diff(r) != 0)[0]
    first = t < (t[changes[0] + 1] - 1e-9 if changes.size else np.inf)
    out.update(step_info(t[first], y[first], yfinal=float(r[0])))
    loaded = t >= LOAD_TIMES[1]
    out["LoadOvershoot"] = float(np.max(np.abs(e[loaded]) / r[loaded]) * 100.0) if max(TESTS[test][2]) > 0 \
        else float("nan")
    return out


def _lqr_weights() -> dict:
    K, _, E = lqr(IDENTIFIED_A, IDENTIFIED_B, np.diag([0.0549, 0.0084]), [[1.0]])
    zd = np.linalg.eigvals(IDENTIFIED_A - IDENTIFIED_B @ np.array([[1.97, 0.14]]))
    return {"K": K[0].tolist(), "continuous poles": np.sort(E.real).tolist(),
            "discrete poles with K": np.sort(zd.real).tolist()}


def _rows(res, pub, lqr_info):
    rows = []

    def add(key, value, note=""):
        p = pub[key]
        rows.append(Row(p["quantity"], p["unit"], p["value"], value, p["source"], note, cause_of(key)))

    for test in TESTS:
        base = res[test]["pid"]
        for kind in KINDS:
            m = res[test][kind]
            k = f"{test}_{kind}"
            if f"{k}_settling" in pub:
                add(f"{k}_settling", m["SettlingTime"], "2 % band of the first set point")
            if f"{k}_overshoot" in pub:
                add(f"{k}_overshoot", m["LoadOvershoot"], "max |e|/r after the first load")
            add(f"{k}_energy", m["Energy"], "60 s test assumed")
            add(f"{k}_energy_pct", 100 * m["Energy"] / base["Energy"])
            add(f"{k}_ise", m["ISE per sample"], f"sum over 0.5 s samples; integral {fmt_number(m['ISE'])} rpm² s")
            add(f"{k}_ise_pct", 100 * m["ISE"] / base["ISE"])
        fz = res[test]["fuzzy_pid"]
        add(f"{test}_fuzzy_energy_change", 100 * (fz["Energy"] / base["Energy"] - 1))
        add(f"{test}_fuzzy_ise_change", 100 * (fz["ISE"] / base["ISE"] - 1))
    de = [100 * (res[t]["fuzzy_pid"]["Energy"] / res[t]["pid"]["Energy"] - 1) for t in TESTS]
    di = [100 * (res[t]["fuzzy_pid"]["ISE"] / res[t]["pid"]["ISE"] - 1) for t in TESTS]
    add("average_fuzzy_energy_change", float(np.mean(de)))
    add("average_fuzzy_ise_change", float(np.mean(di)))
    add("lqr_gain_k1", lqr_info["K"][0], "continuous lqr of eq. (1), Q = diag(0.0549, 0.0084), R = 1")
    add("lqr_gain_k2", lqr_info["K"][1], "same design")
    return rows


def reproduce(out_dir, quick=False, progress=None) -> dict:
    """Run the study; write comparison.csv, report.md, figures; return rows, figures and wall time."""
    t_start = time.perf_counter()
    out, ps, say = begin(out_dir, STUDY, progress)
    systems = {k: build(ps.with_overrides({"controller.type": k})) for k in KINDS}
    trajs, res = {}, {}
    for test in TESTS:
        say(f"{TESTS[test][3]} {test}: PID, fuzzy-PID, LQR")
        trajs[test] = {k: simulate(systems[k].plant, systems[k].controllers, scenario(test)) for k in KINDS}
        res[test] = {k: metrics(trajs[test][k], test) for k in KINDS}
    lqr_info = _lqr_weights()
    rows = _rows(res, load_published(STUDY), lqr_info)
    write_comparison(out / "comparison.csv", rows)

    say("figures 5-7")
    figs = [figure_profiles(trajs, ["nl100", "nl200"], "Fig. 5: no-load test", out / "fig5_noload.png"),
            figure_profiles(trajs, ["ld100", "ld200"], "Fig. 6: loaded test", out / "fig6_loaded.png"),
            figure_profiles(trajs, ["var"], "Fig. 7: speed variation", out / "fig7_speed_variation.png")]
    say("Pareto front over PID gains, LQR weights and fuzzy scalings")
    n = (4, 4, 3) if quick else (30, 20, 22)
    front = pareto.sweep(systems, scenario("var"), REFERENCE, *n)
    points = {k: (res["var"][k]["Energy"], res["var"][k]["ISE"]) for k in KINDS}
    figs.append(pareto.plot_front(front, points, out / "pareto_ise_energy.png"))
    sweep_info = {k: {"designs": len(v[3]), "wall_s": v[4]} for k, v in front.items()}

    text = report_text(res, rows, lqr_info, sweep_info, markdown_table(rows), front)
    write_text(out / "report.md", text)
    wall = time.perf_counter() - t_start
    summary = {"study": STUDY, "quick": quick, "metrics": res, "lqr": lqr_info, "sweep": sweep_info,
               "wall time [s]": wall}
    write_json(summary, out / "summary.json")
    settings = {"parameter set": ps.name, "solver": "rk4 (step 0.5 s), controller sample time 0.5 s",
                "Pareto designs": sum(v["designs"] for v in sweep_info.values()), "quick": quick}
    return {"title": "Maghfiroh et al. (2020): energy-saving DC-motor speed control (PID, LQR, fuzzy-PID)",
            "rows": rows, "figures": [str(f) for f in figs], "wall_s": wall, "metrics": res, "quick": quick,
            "captions": {f.name: FIGURES[f.name] for f in figs}, "causes": CAUSES,
            "settings": settings, "report": str(out / "report.md"), "comparison": str(out / "comparison.csv")}

"""The Markdown report of the maghfiroh2020 study (seed 001); its figures: maghfiroh2020_figures."""

from __future__ import annotations

from .comparison import fmt_number
from .maghfiroh2020_figures import FIGURES, NAMES, TITLES

__all__ = ["report_text", "claims", "CAUSES", "cause_of"]

CAUSES = {
    "saturation": "on the identified model all three controllers start at the 12 V limit (and stay there at "
                  "200 rpm), so their ISE, settling and relative energy differ far less than on the hardware",
    "energy model": "the simulated motor's power grows with the square of its voltage, while the hardware's "
                    "energies imply losses that hardly depend on speed",
    "computation delay": "the fuzzy-PID's settling on the hardware includes the Arduino's computation delay "
                         "(section 3.1), which the simulation does not have",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`)."""


def cause_of(key: str) -> str:
    """The cause of a row of ``maghfiroh2020_published.toml`` by its key (the model section of the report)."""
    if key.startswith("lqr_gain"):
        return ""
    if key.endswith(("_pid_energy_pct", "_pid_ise_pct")):
        return "definition"
    if key.endswith("_settling") and "fuzzy" in key:
        return "computation delay"
    if key.endswith("_energy"):
        return "energy model"
    return "saturation"


def claims(res) -> list[tuple[str, bool, str]]:
    """The paper's claims checked on the simulated tests: (claim, holds, evidence)."""
    out = []
    lowest = [t for t in res if res[t]["lqr"]["Energy"] <= min(res[t][k]["Energy"] for k in res[t]) + 1e-9]
    out.append(("LQR uses the least energy", len(lowest) == len(res),
                "lowest in " + (", ".join(lowest) or "no test") + f" of {len(res)} tests"))
    lowest = [t for t in res if res[t]["lqr"]["ISE"] <= min(res[t][k]["ISE"] for k in res[t]) + 1e-9]
    out.append(("LQR has the lowest ISE", len(lowest) == len(res),
                "lowest in " + (", ".join(lowest) or "no test") + f" of {len(res)} tests"))
    de = {t: 100 * (res[t]["fuzzy_pid"]["Energy"] / res[t]["pid"]["Energy"] - 1) for t in res}
    di = {t: 100 * (res[t]["fuzzy_pid"]["ISE"] / res[t]["pid"]["ISE"] - 1) for t in res}
    saves = all(v < 0 for v in de.values())
    out.append(("fuzzy-PID saves energy against PID", saves,
                ", ".join(f"{t} {v:+.2f} %" for t, v in de.items())))
    out.append(("at a small ISE cost (within +5 %)", all(v < 5 for v in di.values()),
                ", ".join(f"{t} {v:+.2f} %" for t, v in di.items())))
    out.append(("more speed variation, more saving", de["var"] < min(de["nl100"], de["nl200"]),
                f"speed variation {de['var']:+.2f} % vs no-load {de['nl100']:+.2f} % / {de['nl200']:+.2f} %"))
    return out


def _table(res):
    lines = ["| test | controller | RiseTime [s] | SettlingTime [s] | Overshoot [%] | load overshoot [%] | "
             "Energy [J] | % energy | ISE [rpm² s] | % ISE | IAE [rpm s] | ITAE [rpm s²] |",
             "|" + "---|" * 12]
    for t in res:
        b = res[t]["pid"]
        for k, m in res[t].items():
            pe, pi = 100 * m["Energy"] / b["Energy"], 100 * m["ISE"] / b["ISE"]
            cells = [m["RiseTime"], m["SettlingTime"], m["Overshoot"], m["LoadOvershoot"], m["Energy"], pe,
                     m["ISE"], pi, m["IAE"], m["ITAE"]]
            lines.append(f"| {TITLES[t]} | {NAMES[k]} | " + " | ".join(fmt_number(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def report_text(res, rows, lqr_info, sweep_info, comparison_md, front) -> str:
    """The study's report.md."""
    cl = claims(res)
    claim_md = "\n".join(f"- **{c}**: {'holds' if ok else 'does not hold'} ({ev})" for c, ok, ev in cl)
    n_front = {k: int(v[0].size) for k, v in front.items()}
    K = lqr_info["K"]
    figures_md = "\n\n".join(f"![{caption}]({name})" for name, caption in FIGURES.items())
    return f"""# Maghfiroh et al. (2020): PID, LQR and hybrid fuzzy-PID on a DC-motor conveyor

Seed 001, "Hybrid fuzzy-PID like optimal control to reduce energy consumption". The paper's numbers are
hardware
measurements; this study runs the same five tests on the identified model of eq. (1) with an electrical model
that gives the current (docs/models/conveyor.md), and checks the paper's claims.

## Model and its interpretation

- Eq. (1) is read in **discrete time** (stable, DC gain 1/0.06 = 16.67 rpm/V, 12 V → 200 rpm); read in
  continuous time it is unstable with zero DC gain.
- **Ts = 0.5 s**: at 200 rpm all controllers sit at the 12 V limit and the speed follows the open-loop
  response, which settles (2 %) after 67 samples; Table 1's 30 s (PID) and 34 s (fuzzy-PID) give
  Ts = 0.45-0.51 s, and a fit of the PID and LQR settling times at 100 rpm gives 0.475-0.5 s.
- Simulated plant: shaft-referred DC motor with eq. (1)'s DC gain and dominant pole (8.43 s), R = 12 V / 5.5
A,
  no-load current 3.14 A at 200 rpm (from Table 1's PID energy over an assumed 60 s test); loads as belt
  friction μ m g r (μ = 0.1, r = 25 mm) and inertia m r².

## The published LQR gain

K = [1.97 0.14] is exactly the **continuous-time** LQR of eq. (1) with Q = diag(0.0549, 0.0084), R = 1
(h2loop's `lqr` gives K = [{fmt_number(K[0])} {fmt_number(K[1])}]; Kalman's return-difference identity
|1 + K(jωI - A)⁻¹B|² = 1 + (0.0549 ω² + 0.0084)/|det(jωI - A)|² fixes Q). Applied to eq. (1) read in discrete
time, the same K places the poles at {fmt_number(lqr_info['discrete poles with K'][0])} and
{fmt_number(lqr_info['discrete poles with K'][1])}: stable but oscillating at the Nyquist frequency, so it is not the
`dlqr` of the discrete model for any weights that would be chosen for speed tracking. The study uses the
published K with the feed-forward N_r = 2.17 that makes eq. (1)'s DC gain one.

## Claims of the paper, checked in simulation

{claim_md}

Why the simulation differs from the hardware:
- At 200 rpm the steady input is the 12 V limit (eq. (1)'s DC gain), so all three controllers saturate for
  most of the test and give nearly identical speed, energy and ISE; the hardware (LQR 15 s vs PID 30 s at
  200 rpm) evidently had voltage headroom that the identified model does not.
- At 100 rpm all three controllers start at the 12 V limit as well, so the rise - which dominates ISE - is
  the same; differences come from overshoot and settling only (a few %), not the 30 % ISE gap measured.
- Energy: a linear motor consistent with eq. (1) draws a steady current proportional to speed (P ∝ u²);
  the hardware's energies (2264 J at 200 rpm vs 1192 J at 100 rpm) imply a nearly speed-independent current
  (constant losses), so absolute energies at low speed are about half the published ones.
- Settling times of the fuzzy-PID in the paper include computation delay on the Arduino (section 3.1); the
  simulation has none.

## Simulated tests

Settling "–": the speed does not stay within the 2 % band of the first set point (before the set point
changes); load overshoot "–": no load in that test.

{_table(res)}
## Published against reproduced

ISE in the paper has the magnitude of a sum of squared errors over logged samples; the `ise` rows compare
with Σ e_k² over the 0.5 s samples, the % rows use ∫e² dt.

{comparison_md}
## Beyond the paper: ISE against energy

Speed-variation test; designs: PID Kp × Ki grid ({n_front['pid']}), LQR dlqr weights q1 × q2 with R = 1
({n_front['lqr']}), fuzzy-PID scalings kp_max × e_scale × p_scale ({n_front['fuzzy_pid']}); wall times
{', '.join(f"{k} {v['wall_s']:.1f} s" for k, v in sweep_info.items())} (including compilation); the
front is the last figure below.

## Figures

{figures_md}
"""

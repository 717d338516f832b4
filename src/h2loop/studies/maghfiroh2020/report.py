"""The report of the Maghfiroh et al. (2020) study as a :class:`~h2loop.studies.report.Report`: the model and
its interpretation, the published LQR gain, the paper's claims checked in simulation, the simulated tests, the
comparison and the ISE-versus-energy sweep beyond the paper."""

from __future__ import annotations

from ..comparison import fmt_number
from ..report import Comparison, Items, Paragraph, Report, Section, Table
from .figures import NAMES, TITLES

__all__ = ["build", "claims"]

TITLE = "Maghfiroh et al. (2020): PID, LQR and hybrid fuzzy-PID on a DC-motor conveyor"
_INTRO = ("Seed 001, \"Hybrid fuzzy-PID like optimal control to reduce energy consumption\". The paper's numbers "
          "are hardware measurements; this study runs the same five tests on the identified model of eq. (1) "
          "with an electrical model that gives the current (docs/models/conveyor.md), and checks the paper's "
          "claims.")
_MODEL = Section("Model and its interpretation", (Items((
    "Eq. (1) is read in **discrete time** (stable, DC gain 1/0.06 = 16.67 rpm/V, 12 V → 200 rpm); read in "
    "continuous time it is unstable with zero DC gain.",
    "**Ts = 0.5 s**: at 200 rpm all controllers sit at the 12 V limit and the speed follows the open-loop "
    "response, which settles (2 %) after 67 samples; Table 1's 30 s (PID) and 34 s (fuzzy-PID) give "
    "Ts = 0.45-0.51 s, and a fit of the PID and LQR settling times at 100 rpm gives 0.475-0.5 s.",
    "Simulated plant: shaft-referred DC motor with eq. (1)'s DC gain and dominant pole (8.43 s), R = 12 V / 5.5 "
    "A, no-load current 3.14 A at 200 rpm (from Table 1's PID energy over an assumed 60 s test); loads as belt "
    "friction μ m g r (μ = 0.1, r = 25 mm) and inertia m r².")),))
_WHY = Items((
    "At 200 rpm the steady input is the 12 V limit (eq. (1)'s DC gain), so all three controllers saturate for "
    "most of the test and give nearly identical speed, energy and ISE; the hardware (LQR 15 s vs PID 30 s at "
    "200 rpm) evidently had voltage headroom that the identified model does not.",
    "At 100 rpm all three controllers start at the 12 V limit as well, so the rise - which dominates ISE - is "
    "the same; differences come from overshoot and settling only (a few %), not the 30 % ISE gap measured.",
    "Energy: a linear motor consistent with eq. (1) draws a steady current proportional to speed (P ∝ u²); "
    "the hardware's energies (2264 J at 200 rpm vs 1192 J at 100 rpm) imply a nearly speed-independent current "
    "(constant losses), so absolute energies at low speed are about half the published ones.",
    "Settling times of the fuzzy-PID in the paper include computation delay on the Arduino (section 3.1); the "
    "simulation has none."))
_HEADER = ("test", "controller", "RiseTime [s]", "SettlingTime [s]", "Overshoot [%]", "load overshoot [%]",
           "Energy [J]", "without regeneration [J]", "% energy", "ISE [rpm² s]", "% ISE", "IAE [rpm s]",
           "ITAE [rpm s²]")


def _lowest(metrics, what: str) -> list[str]:
    return [t for t, by in metrics.items()
            if getattr(by["lqr"], what) <= min(getattr(m, what) for m in by.values()) + 1e-9]


def claims(metrics) -> list[tuple[str, bool, str]]:
    """The paper's claims checked on the simulated tests (test → controller → RunMetrics): (claim, holds,
    evidence)."""
    n, out = len(metrics), []
    for claim, what in (("LQR uses the least energy", "energy"), ("LQR has the lowest ISE", "ise")):
        low = _lowest(metrics, what)
        out.append((claim, len(low) == n, "lowest in " + (", ".join(low) or "no test") + f" of {n} tests"))
    de = {t: 100 * (by["fuzzy_pid"].energy / by["pid"].energy - 1) for t, by in metrics.items()}
    di = {t: 100 * (by["fuzzy_pid"].ise / by["pid"].ise - 1) for t, by in metrics.items()}
    out.append(("fuzzy-PID saves energy against PID", all(v < 0 for v in de.values()),
                ", ".join(f"{t} {v:+.2f} %" for t, v in de.items())))
    out.append(("at a small ISE cost (within +5 %)", all(v < 5 for v in di.values()),
                ", ".join(f"{t} {v:+.2f} %" for t, v in di.items())))
    out.append(("more speed variation, more saving", de["var"] < min(de["nl100"], de["nl200"]),
                f"speed variation {de['var']:+.2f} % vs no-load {de['nl100']:+.2f} % / {de['nl200']:+.2f} %"))
    return out


def _lqr(lqr) -> Section:
    K, zd = lqr.K, lqr.discrete_poles
    return Section("The published LQR gain", (Paragraph(
        "K = [1.97 0.14] is exactly the **continuous-time** LQR of eq. (1) with Q = diag(0.0549, 0.0084), R = 1 "
        f"(h2loop's `lqr` gives K = [{fmt_number(K[0])} {fmt_number(K[1])}]; Kalman's return-difference identity "
        "|1 + K(jωI - A)⁻¹B|² = 1 + (0.0549 ω² + 0.0084)/|det(jωI - A)|² fixes Q). Applied to eq. (1) read in "
        f"discrete time, the same K places the poles at {fmt_number(zd[0])} and {fmt_number(zd[1])}: stable but "
        "oscillating at the Nyquist frequency, so it is not the `dlqr` of the discrete model for any weights "
        "that would be chosen for speed tracking. The study uses the published K with the feed-forward "
        "N_r = 2.17 that makes eq. (1)'s DC gain one."),))


def _tests(metrics) -> Section:
    rows = []
    for t, by in metrics.items():
        b = by["pid"]
        for k, m in by.items():
            cells = [m.step["RiseTime"], m.settling_time, m.step["Overshoot"], m.load_overshoot, m.energy,
                     m.energy_without_regeneration, 100 * m.energy / b.energy, m.ise, 100 * m.ise / b.ise, m.iae,
                     m.itae]
            rows.append((TITLES[t], NAMES[k], *(fmt_number(c) for c in cells)))
    gap = {(t, k): 100 * (m.energy_without_regeneration / m.energy - 1) for t, by in metrics.items()
           for k, m in by.items()}
    (t, k), g = max(gap.items(), key=lambda kv: kv[1])
    return Section("Simulated tests", (
        Paragraph("Settling \"–\": the speed does not stay within the 2 % band of the first set point (before the "
                  "set point changes); load overshoot \"–\": no load in that test."),
        Table(_HEADER, tuple(rows)),
        Paragraph("Energy without crediting regeneration (∫u i⁺ dt, the driver returns no current to its "
                  f"supply): at most {fmt_number(g)} % above ∫u i dt ({TITLES[t]}, {NAMES[k]}).")))


def _beyond(fronts) -> Section:
    n = {k: f.designs for k, f in fronts.items()}
    walls = ", ".join(f"{k} {f.wall_s:.1f} s" for k, f in fronts.items())
    return Section("Beyond the paper: ISE against energy", (Paragraph(
        f"Speed-variation test; designs: PID Kp × Ki grid ({n['pid']}), LQR dlqr weights q1 × q2 with R = 1 "
        f"({n['lqr']}), fuzzy-PID scalings kp_max × e_scale × p_scale ({n['fuzzy_pid']}); wall times {walls} "
        "(including compilation); the front is the last figure below."),))


def build(res, rows, figures) -> Report:
    """The report from the study's :class:`~.study.Results`, comparison ``rows`` and ``figures``."""
    claim_items = tuple(f"**{c}**: {'holds' if ok else 'does not hold'} ({ev})" for c, ok, ev in claims(res.metrics))
    checked = Section("Claims of the paper, checked in simulation", (
        Items(claim_items), Paragraph("Why the simulation differs from the hardware:"), _WHY))
    comparison = Comparison("Published against reproduced", before=(Paragraph(
        "ISE in the paper has the magnitude of a sum of squared errors over logged samples; the `ise` rows "
        "compare with Σ e_k² over the 0.5 s samples, the % rows use ∫e² dt."),))
    sections = (_MODEL, _lqr(res.lqr), checked, _tests(res.metrics), comparison, _beyond(res.fronts))
    return Report(TITLE, (Paragraph(_INTRO),), tuple(rows), sections, tuple(figures))

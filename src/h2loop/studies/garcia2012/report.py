"""The report of the García et al. (2012) study, as a :class:`~h2loop.studies.report.Report`: how it was run,
the published-versus-reproduced rows, then one section per part of the paper (nominal point, the pairing
analysis, tuning, set-point tracking, reachability, disturbances, operating points), the claims checked, the
deviations explained, and the figures."""

from __future__ import annotations

from ..report import Items, Paragraph, Report, Section
from . import tables
from .optimise import DELTA, HORIZON, WEIGHT

__all__ = ["build"]

_METHOD = (
    "García, Serra, Llorca, Riera (2012), *Design of linear controllers applied to an ethanol steam "
    "reformer for PEM fuel cell applications*, reproduced on the model of docs/models/reformer.md "
    "(parameter set `garcia2012`, 15 nodes per stage, 285 states). The paper's own model "
    "constants are not public: the model is calibrated to Table 2, the 11 s delay and the H2 "
    "optimum in T_F2 (docs/studies/garcia2012.md §1), so closed-loop numbers are this model's, not García's.")
_TUNING = (
    "ZN: Ziegler-Nichols reaction curve (tangent fit), as the paper's Z-N rows. SIMC: Skogestad's rule on the "
    "least-squares FOPDT with τc = max(2L, T/3); these are the 'h2loop SIMC' gains of the closed loops "
    "(signs from the gain matrix). Gains in units of the manipulated input per mol/s of the controlled flow, "
    "integral gains per second (docs/studies/garcia2012.md §4); the FOPDT gain K is scaled (per unit).")
_OPTIMISED = (
    "Optimised: SIMC gains refined by Nelder-Mead (`h2loop.analysis.optimize_pi`, each gain scaled by "
    "×0.1…×10, a fixed budget of closed-loop runs) to minimise J = ISE of the F_H2 and F_CO errors + "
    f"λ ∫ (input moves per 1 s tick)² dt, errors and moves relative and divided by the change size "
    f"δ = {100 * DELTA:g} % (J in s), λ = {WEIGHT:g}, on a {HORIZON:.0f} s scenario: CO reference +δ at "
    "20 s, H2 reference +δ (structures 1-2), −δ (3, 5) or held (4) at 250 s, changes reachable at "
    "steady state on this model. Settling and overshoot: the published set-point test with these "
    "gains (also in the tracking table below).")
_SIGNS = (
    "Structures 4 and 5 pair F_H2 with inputs of tiny, *negative* gain on this model "
    "(g(F_H2, T_in) ≈ −0.0017, g(F_H2, T_F1) ≈ −0.076): the published positive gains drive them the wrong "
    "way, and h2loop's tuned gains (sign from the gain matrix) saturate the input instead.")
_DEVIATIONS = (
    "Structure 1's moves differ from Fig. 2 (F_W rises instead of falling): in this model F_CO is set by "
    "the WGS equilibrium of stage 3 and rises 2.4 % per % of ethanol (docs/studies/garcia2012.md §3 and §5), so "
    "more water is needed to hold CO down while ethanol raises H2.",
    "Structures 3-5: the published targets need input moves beyond the actuator limits here (reachability "
    "table); they are reported as not reachable, with the saturated moves.",
    "Table 3's temperature-loop gains (1e4-1e6) are read in absolute units (K per mol/s, integral gains "
    "per second; docs/studies/garcia2012.md §4); the paper does not state its units.",
)


def _nominal(res) -> Section:
    return Section("Nominal point and dynamics", (Items((
        f"outlet F_H2 = {res.y0[0]:.6g} mol/s, F_CO = {res.y0[1]:.6g} mol/s (Table 2: 6.39e-3, 1.34e-4);",
        f"C, H, O atom balances closed to {res.controllability.atom_closure:.1e} relative;",
        f"pure delay (t2% of F_H2 after a +10 % F_E step): {res.t2:.2f} s (paper: ≈ 11 s).")),))


def _controllability(res) -> Section:
    c = res.controllability
    return Section("Controllability: all 30 pairings (scaled gains, central differences h = 0.01)", (
        Paragraph("Gain matrix (rows F_H2, F_CO; columns F_E, F_W, T_in, T_F1, T_F2, T_F3):"),
        tables.gains_table(c.G), tables.large_signal(c.G_10pct), tables.ranking_table(c.ranking)))


def _tuning(res) -> Section:
    return Section("Tuning (FOPDT of simulated +1 % steps; PI gains in absolute units, parallel form)", (
        Paragraph(_TUNING), tables.tuning_table(res), Paragraph(_OPTIMISED), tables.optimised_table(res)))


def _tests(res) -> tuple[Section, ...]:
    return (
        Section("Set-point tracking (published scenarios)", (
            Paragraph("Settling: both outputs within 2 % of the change (relative to the references) for good; "
                      "overshoot in % of the change; moves in % of nominal at the end of each window ('lim': at "
                      "the actuator limit); gains in the units of the tuning table."),
            tables.tracking_table(res))),
        Section("Reachability on this model (steady state, actuator limits of docs/studies/garcia2012.md §4)",
                (tables.reach_table(res), Paragraph(_SIGNS))),
        Section("Disturbance rejection (2 % steps of the non-manipulated inputs, h2loop SIMC gains)", (
            Paragraph("Deviations from the references in %, counted from the moment each step is applied; 'at "
                      "next step': just before the next disturbance (the end of the run for the last)."),
            tables.disturbance_table(res))),
        Section("Structure 1 from other operating points (Table 3 gains, +10 %/+10 %)", (tables.ops_table(res),)),
    )


def build(study, res, rows, figures, claims) -> Report:
    """The report of ``study`` (a :class:`~.study.Garcia2012`) from its results ``res``, comparison ``rows``,
    ``figures`` and checked ``claims``."""
    intro = (Paragraph(_METHOD + (" **Quick mode**: structure 1 only, short horizons." if study.quick else "")),)
    sections = (_nominal(res), _controllability(res), _tuning(res), *_tests(res),
                Section("The paper's claims", (tables.claims_table(claims),)),
                Section("Deviations and why", (Items(_DEVIATIONS),)))
    return Report(study.title, intro=intro, rows=tuple(rows), sections=sections, figures=tuple(figures))

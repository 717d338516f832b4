"""The report of the Hung & Lim (2020) study, as a :class:`~h2loop.studies.report.Report`: how it was run, the
published-versus-reproduced rows, the reference values of an independent implementation (full runs), the
physical-consistency findings and the figures."""

from __future__ import annotations

from ..comparison import fmt_number
from ..report import Paragraph, Report, Section, Table
from . import comparison, consistency

__all__ = ["build"]

_METHOD = ("Parameter set `hung2020`: the paper's equations (1)-(21) completed as docs/studies/hung2020.md "
           "describes (every constant tagged P given / T typical / C calibrated / N numerical in "
           "`params/hung2020.toml`). RK4 with h = 1 ms, controller and grade sampled every 10 ms. Stack "
           "power, flows and stage speeds are means over the last 5 s of each stage ([110, 120) s for the "
           "cell and pressure sweeps); forces and velocities are maxima; distances are final values.")


def _reference(res) -> Section:
    rows = tuple((c, q, fmt_number(r), fmt_number(h), f"{e:.1e}") for c, q, r, h, e in comparison.reference_rows(res))
    return Section("Reference values of an independent implementation", (
        Paragraph("The same model implemented independently (RK4, 1 ms; docs/studies/hung2020.md §3) against "
                  "h2loop (values to 4 digits; the relative error is computed on the full values):"),
        Table(("case", "quantity", "reference", "h2loop", "rel. error"), rows)))


def build(study, res, rows, figures, published) -> Report:
    """The report of ``study`` (a :class:`~.study.Hung2020`) from its results ``res``, comparison ``rows``,
    ``figures`` and the published numbers by key."""
    intro = []
    if study.quick:
        s = res.setup
        intro.append(Paragraph(f"*Reduced run ({s.duration:g} s, stages at {s.stages[0]:g} / {s.stages[1]:g} "
                               "s, fewer designs): the numbers below are not the paper's scenario.*"))
    intro.append(Paragraph(_METHOD))
    sections = [_reference(res)] if not study.quick else []
    text, _ = consistency.findings(published, res.params, res.contrast())
    sections.append(Section("Physical consistency of the published numbers", tuple(Paragraph(t) for t in text)))
    return Report(study.title, tuple(intro), tuple(rows), tuple(sections), tuple(figures))

"""The values of the study's runs that the published numbers of Maghfiroh et al. (2020) compare with.

:func:`values` computes, by ``(case, metric)``, every value ``studies/data/maghfiroh2020_published.toml``
names: per test and controller (``"nl100/pid"``) settling time, load overshoot, energy, ISE and their % of
the PID's; per test the fuzzy-PID's changes against the PID (Table 4); their means over the tests; the
published LQR gain.
"""

from __future__ import annotations

import numpy as np

from ..comparison import fmt_number
from ..published import Computed

__all__ = ["values", "CAUSES"]

CAUSES = {
    "saturation": "on the identified model all three controllers start at the 12 V limit (and stay there at "
                  "200 rpm), so their ISE, settling and relative energy differ far less than on the hardware",
    "energy model": "the simulated motor's power grows with the square of its voltage, while the hardware's "
                    "energies imply losses that hardly depend on speed",
    "computation delay": "the fuzzy-PID's settling on the hardware includes the Arduino's computation delay "
                         "(section 3.1), which the simulation does not have",
}
"""The study's own causes of deviation (with :data:`h2loop.studies.comparison.CAUSES`)."""


def _run_values(case: str, m, base) -> dict:
    return {(case, "settling time [s]"): m.settling_time, (case, "load overshoot [%]"): m.load_overshoot,
            (case, "energy [J]"): Computed(m.energy, "60 s test assumed; without crediting regeneration (i⁺ only) "
                                                     f"{fmt_number(m.energy_without_regeneration)} J"),
            (case, "energy in % of PID [%]"): 100 * m.energy / base.energy,
            (case, "ISE per sample [rpm²]"): Computed(m.ise_per_sample, "sum over 0.5 s samples; integral "
                                                                        f"{fmt_number(m.ise)} rpm² s"),
            (case, "ISE in % of PID [%]"): 100 * m.ise / base.ise}


def values(res) -> dict:
    """Every value the published numbers name (:class:`~.study.Results` ``res``)."""
    out = {}
    for test, by_kind in res.metrics.items():
        base, fz = by_kind["pid"], by_kind["fuzzy_pid"]
        for kind, m in by_kind.items():
            out |= _run_values(f"{test}/{kind}", m, base)
        out[(test, "fuzzy-PID energy change against PID [%]")] = 100 * (fz.energy / base.energy - 1)
        out[(test, "fuzzy-PID ISE change against PID [%]")] = 100 * (fz.ise / base.ise - 1)
    for what in ("energy", "ISE"):
        changes = [out[(t, f"fuzzy-PID {what} change against PID [%]")] for t in res.metrics]
        out[("all tests", f"mean fuzzy-PID {what} change against PID [%]")] = float(np.mean(changes))
    out[("LQR design", "K1 [V/rpm]")], out[("LQR design", "K2 [V/rpm]")] = res.lqr.K
    return out

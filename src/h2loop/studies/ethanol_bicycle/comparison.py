"""The values of the chain study that the reference values of docs/studies/ethanol_bicycle.md §2 compare with:
the initial state, the coupling check at 240 s, and the 1 h rides' cumulative numbers (full runs only)."""

from __future__ import annotations

import numpy as np

from ...systems.ethanol_bicycle_init import steady_chain
from ..published import NotComputed

__all__ = ["values", "CAUSES"]

CAUSES = {"not run": "not run in the reduced mode (a 240 s ride, no flat ride)"}
_CUMULATIVE = ("final distance [m]", "final ethanol used [mol]", "ethanol per km [g/km]", "final H2 produced [mol]",
               "final H2 oxidised [mol]", "final H2 consumed [mol]", "final H2 purged [mol]",
               "final stack energy [J]", "final wheel energy [J]", "system efficiency [-]", "wheel efficiency [-]")
"""The rides' cumulative metrics compared (energies in MJ, as the reference values)."""


def _at(c, label, t):
    i = int(np.argmin(np.abs(np.asarray(c["time [s]"]) - t)))
    return float(np.asarray(c[label])[i]) if abs(float(c["time [s]"][i]) - t) < 1e-9 else None


def values(res) -> dict:
    """Every value the reference values name, by ``(case, metric)`` (:class:`~.study.Results` ``res``)."""
    c, m = res.stair.trajectory.columns, res.stair.summary
    t = np.asarray(c["time [s]"])
    st = steady_chain(res.params)
    p_240 = _at(c, "buffer pressure [bar]", 240.0)
    if p_240 is None:
        p_240 = NotComputed("the ride ends before 240 s", "not run")
    out = {("stair", "buffer pressure at 240 s [bar]"): p_240,
           ("stair", "min buffer pressure, first 240 s [bar]"): float(np.min(np.asarray(c["buffer pressure [bar]"])
                                                                            [t <= 240])),
           ("stair", "min PAS derate, first 240 s [-]"): float(np.min(np.asarray(c["PAS derate [-]"])[t <= 240])),
           ("stair", "derate time [s]"): m["derate time [s]"],
           ("initial state", "anode H2 pressure [bar]"): float(c["anode H2 pressure [bar]"][0]),
           ("initial state", "reformer H2 [mmol/s]"): 1e3 * float(c["reformer H2 [mol/s]"][0]),
           ("initial state", "PrOx air [mmol/s]"): 1e3 * float(c["air to PrOx [mol/s]"][0]),
           ("initial state", "per-tube ethanol multiple z_E [-]"): float(st["z"][0])}
    full = bool(m["final distance [m]"]) and float(t[-1]) >= 3600.0
    why = NotComputed(f"the reference values are at 3600 s, the ride is {float(t[-1]):g} s", "not run")
    out |= _cumulative("stair", m if full else why)
    out[("stair", "max anode CO [ppm]")] = m["max anode CO [ppm]"] if full else why
    flat = NotComputed("the flat ride is not run in the reduced mode", "not run")
    return out | _cumulative("flat", res.flat.summary if res.flat is not None else flat)


def _cumulative(case, m) -> dict:
    """The cumulative values of a ride's summary ``m``, or ``m`` itself for each when it is NotComputed."""
    if isinstance(m, NotComputed):
        return {(case, k.replace("[J]", "[MJ]")): m for k in _CUMULATIVE}
    return {(case, k.replace("[J]", "[MJ]")): m[k] / 1e6 if k.endswith("[J]") else m[k] for k in _CUMULATIVE}



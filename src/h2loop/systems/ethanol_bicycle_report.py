"""The chain's trajectory columns (chain spec §11), balances (§8) and summary metrics.

:func:`with_columns` adds every component output evaluated on the logged samples, the total ``condensate``
(condenser + buffer), and turns the rate columns into interval means over ``[t_{m−1}, t_m]`` (row 0 keeps the
initial value) from the totalised states: ``ethanol feed``, ``water feed``, ``reformer H2``, ``reformer CO``,
``stack H2`` (Δ H2 consumed), ``stack power`` (Δ stack energy) and ``air to PrOx``. :func:`balances` gives the
residuals of the downstream C, H, O, N atoms and of the H2 ledger at every row::

    reformer outlet + PrOx air = purge + condensate + stack uptake (as H2) + Δn_B
    H2 produced = H2 oxidised + H2 consumed + H2 purged + Δn_H2,B

Energy (§8): LHV_EtOH = 1235.23 kJ/mol (liquid), η_sys = E_fc/(n_EtOH LHV), η_wheel = W_m/(n_EtOH LHV),
ethanol per km = 46.068 n_EtOH/(x/1000) g/km.
"""

from __future__ import annotations

import numpy as np

from ..core.trajectory import Trajectory
from ..models.streams import ATOMS, H2O, O2_ATOMS, SPECIES
from ..sim.outputs import output_columns

__all__ = ["with_columns", "balances", "summarize", "metric_reductions", "OVERVIEW", "LHV_ETHANOL",
           "MOLAR_MASS_ETHANOL"]

LHV_ETHANOL = 1235.23e3
"""J/mol, liquid ethanol (1277.546 kJ/mol gas − 42.32 vaporisation; chain spec §8)."""
MOLAR_MASS_ETHANOL = 46.068
OVERVIEW = ("speed [m/s]", "buffer pressure [bar]", "ethanol feed [mol/s]", "water feed [mol/s]",
            "reformer H2 [mol/s]", "stack H2 [mol/s]", "anode CO [ppm]", "stack power [W]", "PAS derate [-]")
_MEANS = {"ethanol feed [mol/s]": "ethanol used [mol]", "water feed [mol/s]": "water used [mol]",
          "reformer H2 [mol/s]": "H2 produced [mol]", "reformer CO [mol/s]": "outlet.CO produced [mol]",
          "stack H2 [mol/s]": "H2 consumed [mol]", "stack power [W]": "stack energy [J]",
          "air to PrOx [mol/s]": "prox.air fed [mol]"}


def with_columns(traj: Trajectory, plant, params=None) -> Trajectory:
    """``traj`` with the outputs, the total condensate and the interval-mean rates (module docstring)."""
    cols = dict(traj.columns)
    for label, col in output_columns(plant, cols).items():
        cols.setdefault(label, col)
    cols["condensate [mol]"] = (np.asarray(cols["condenser.condensate [mol]"])
                                + np.asarray(cols["buffer.condensate [mol]"]))
    t = np.asarray(cols["time [s]"])
    for rate, total in _MEANS.items():
        c = np.asarray(cols[total])
        mean = np.array(cols.get(rate, np.zeros_like(c)), dtype=float)
        mean[..., 1:] = np.diff(c, axis=-1) / np.diff(t, axis=-1)
        cols[rate] = mean
    return Trajectory(cols, traj.status, dict(traj.meta))


_PUBLIC = {"outlet.H2 produced [mol]": "H2 produced [mol]", "buffer.H2 inventory [mol]": "buffer H2 [mol]",
           "buffer.H2 purged [mol]": "H2 purged [mol]"}


def _species(cols, fmt):
    labels = [fmt.format(s) for s in SPECIES]
    return np.stack([np.asarray(cols[_PUBLIC.get(k, k)]) for k in labels], axis=-1)


def balances(cols, params) -> dict:
    """Residuals at every row [mol]: ``"atoms"`` (n, 4) for C, H, O, N, ``"H2 ledger"`` (n,), and the scales."""
    y_o2 = params["plant.prox.air_oxygen_fraction"]
    produced = _species(cols, "outlet.{} produced [mol]")
    air = np.asarray(cols["prox.air fed [mol]"])
    held = _species(cols, "buffer.{} inventory [mol]")
    purged = _species(cols, "buffer.{} purged [mol]")
    cond = np.asarray(cols["condensate [mol]"])
    used = np.asarray(cols["H2 consumed [mol]"])
    n2 = np.array([0.0, 0.0, 0.0, 2.0])
    a_in = produced @ ATOMS + air[:, None] * (y_o2 * O2_ATOMS + (1.0 - y_o2) * n2)
    a_out = purged @ ATOMS + cond[:, None] * ATOMS[H2O] + used[:, None] * ATOMS[0] + (held - held[0]) @ ATOMS
    ledger = (np.asarray(cols["H2 produced [mol]"]) - np.asarray(cols["H2 oxidised [mol]"]) - used
              - np.asarray(cols["H2 purged [mol]"]) - (held[:, 0] - held[0, 0]))
    return {"atoms": a_in - a_out, "atoms in": a_in, "H2 ledger": ledger,
            "H2 produced": np.asarray(cols["H2 produced [mol]"])}


_FINALS = ("distance [m]", "ethanol used [mol]", "water used [mol]", "H2 produced [mol]", "H2 oxidised [mol]",
           "H2 consumed [mol]", "H2 purged [mol]", "stack energy [J]", "wheel energy [J]")


def _same(v):
    return v


def _per_km(n_e, x):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(x > 0, MOLAR_MASS_ETHANOL * n_e / (x / 1000.0), np.nan)


def _efficiency(energy, n_e):
    return energy / (n_e * LHV_ETHANOL)


def metric_reductions(duration: float, tick: float = 1.0) -> dict:
    """:func:`summarize`'s metrics as running reductions of a run of ``duration`` [s] logging every supervisor
    tick ``tick`` [s]: ``{metric: (keys, combine)}`` (:attr:`~h2loop.systems.base.System.reductions`).

    The same definitions over the same samples: finals, the extremes of anode CO, buffer pressure and PAS
    derate, and the derate time as ``tick`` × the number of samples before the last with ``s_p < 1`` (the
    sample mean of the indicator ``PAS derated`` over ``[0, duration)`` times their count). The total
    condensate (a sum of two logged columns) is left to the logged path.
    """
    n = round(duration / tick)

    def derate_time(mean):
        return tick * np.round(mean * n)

    out = {f"final {k}": (((k, "final"),), _same) for k in _FINALS}
    out |= {"system efficiency [-]": ((("stack energy [J]", "final"), ("ethanol used [mol]", "final")), _efficiency),
            "wheel efficiency [-]": ((("wheel energy [J]", "final"), ("ethanol used [mol]", "final")), _efficiency),
            "ethanol per km [g/km]": ((("ethanol used [mol]", "final"), ("distance [m]", "final")), _per_km),
            "max anode CO [ppm]": ((("anode CO [ppm]", "max"),), _same),
            "min buffer pressure [bar]": ((("buffer pressure [bar]", "min"),), _same),
            "max buffer pressure [bar]": ((("buffer pressure [bar]", "max"),), _same),
            "min PAS derate [-]": ((("PAS derate [-]", "min"),), _same)}
    if n >= 1:
        out["derate time [s]"] = ((("PAS derated [-]", "sample_mean", 0.0, float(duration)),), derate_time)
    return out


def summarize(traj) -> dict:
    """Final cumulative values, efficiencies, ethanol per km, worst anode CO, buffer range, derate time."""
    c = traj.columns
    last = {k: float(np.asarray(c[k])[-1]) for k in (
        "distance [m]", "ethanol used [mol]", "water used [mol]", "H2 produced [mol]", "H2 oxidised [mol]",
        "H2 consumed [mol]", "H2 purged [mol]", "stack energy [J]", "wheel energy [J]", "condensate [mol]")}
    n_e, x = last["ethanol used [mol]"], last["distance [m]"]
    t = np.asarray(c["time [s]"])
    derate = np.asarray(c["PAS derate [-]"])
    out = {f"final {k}": v for k, v in last.items()}
    out |= {"system efficiency [-]": last["stack energy [J]"] / (n_e * LHV_ETHANOL),
            "wheel efficiency [-]": last["wheel energy [J]"] / (n_e * LHV_ETHANOL),
            "ethanol per km [g/km]": MOLAR_MASS_ETHANOL * n_e / (x / 1000.0) if x > 0 else float("nan"),
            "max anode CO [ppm]": float(np.max(c["anode CO [ppm]"])),
            "min buffer pressure [bar]": float(np.min(c["buffer pressure [bar]"])),
            "max buffer pressure [bar]": float(np.max(c["buffer pressure [bar]"])),
            "derate time [s]": float(np.sum(derate[:-1] < 1.0) * (t[1] - t[0])) if len(t) > 1 else 0.0,
            "min PAS derate [-]": float(np.min(derate))}
    return out



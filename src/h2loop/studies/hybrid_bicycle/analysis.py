"""The hybrid study's findings from its sweeps: one table of designs, the Pareto front of hydrogen per km
against stack size, and the answer to the spec's question (hybrid.md §8).

A design *rides* the route when it finishes and keeps ``v ≥ 0.97 v_ref`` after 200 m without leaving SOC
[0, 1] (``ride feasible``, §7). Hydrogen is compared SOC-corrected (§7), since no design returns its battery
exactly to 0.7; whether it sustains the charge (``|ΔSOC| ≤ 0.01``) is reported beside it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["designs_table", "pareto_front", "answer", "answer_text", "M", "CELLS", "CAP"]

CELLS, CAP = "plant.stack.cells", "plant.battery.capacity"


def M(name: str) -> str:
    """The results column of metric ``name``."""
    return f"metric:{name}"


def designs_table(frames: dict) -> pd.DataFrame:
    """All designs of all sweeps in one frame, with ``route`` and ``ems`` columns (failed designs kept)."""
    parts = []
    for (route, ems), df in frames.items():
        df = df.copy()
        df["route"], df["ems"] = route, ems
        parts.append(df)
    out = pd.concat(parts, ignore_index=True)
    out["rides"] = (out["status"] == "ok") & (out[M("ride feasible")] > 0.5)
    return out


def pareto_front(df: pd.DataFrame, metric: str = "SOC-corrected hydrogen [g/km]") -> pd.DataFrame:
    """The designs not dominated in (stack cells, ``metric``), both minimised, among the designs that ride;
    sorted by cells. A design is dominated when another has no more cells and no more hydrogen, and is
    strictly better in one."""
    d = df[df["rides"]].sort_values([CELLS, M(metric)])
    best, keep = np.inf, []
    for idx, row in d.iterrows():
        h = row[M(metric)]
        if h < best:  # the first (least hydrogen) design of each stack size that beats every smaller stack
            keep.append(idx)
            best = h
    return d.loc[keep]


def answer(df: pd.DataFrame, base: dict, route: str = "R1") -> dict:
    """The smallest stack that rides ``route`` with a battery (and how: energy manager, capacity, H2/km)
    against the smallest stack-only bike that rides it (``base``: :func:`~.cases.baseline`)."""
    d = df[(df["route"] == route) & df["rides"]]
    only = sorted(k for k, v in base.items() if v["ride feasible"])
    out = {"route": route, "stack-only smallest cells": only[0] if only else None,
           "stack-only hydrogen [g/km]": base[only[0]]["hydrogen [g/km]"] if only else None}
    if d.empty:
        return out | {"hybrid smallest cells": None}
    k_min = float(d[CELLS].min())
    at = d[d[CELLS] == k_min].sort_values(M("SOC-corrected hydrogen [g/km]"))  # undefined (NaN) last
    best = at.iloc[0]
    out |= {"hybrid smallest cells": k_min, "energy manager": best["ems"], "capacity [A h]": float(best[CAP]),
            "hydrogen [g/km]": float(best[M("hydrogen [g/km]")]),
            "SOC-corrected hydrogen [g/km]": float(best[M("SOC-corrected hydrogen [g/km]")]),
            "SOC change [-]": float(best[M("SOC change [-]")]),
            "smallest capacity riding at that stack [A h]": float(at[CAP].min()),
            "energy managers riding at that stack": sorted(set(at["ems"]))}
    if only:
        h0 = out["stack-only hydrogen [g/km]"]
        out["extra hydrogen [%]"] = 100.0 * (out["SOC-corrected hydrogen [g/km]"] / h0 - 1.0)
    return out


def answer_text(a: dict, v_ref: float) -> str:
    """One paragraph for the report."""
    r = a["route"]
    k0 = a["stack-only smallest cells"]
    only = (f"the stack-only bicycle needs k ≥ {k0:g} cells ({a['stack-only hydrogen [g/km]']:.4f} g/km at "
            f"k = {k0:g})" if k0 is not None else "no stack-only bicycle of the baseline rides it")
    if a.get("hybrid smallest cells") is None:
        return f"On {r}: no hybrid design of the sweep rides it at {v_ref} m/s; {only}."
    text = (f"On {r}: **yes** — k = {a['hybrid smallest cells']:g} cells with a battery ride it at {v_ref} m/s "
            f"(from {a['smallest capacity riding at that stack [A h]']:g} Ah; energy managers "
            f"{', '.join(a['energy managers riding at that stack'])}); the least hydrogen there is "
            f"{a['SOC-corrected hydrogen [g/km]']:.4f} g/km SOC-corrected ({a['hydrogen [g/km]']:.4f} g/km "
            f"measured, ΔSOC = {a['SOC change [-]']:+.3f}; {a['energy manager']}, {a['capacity [A h]']:g} Ah), "
            f"where {only}")
    if "extra hydrogen [%]" in a:
        text += f": {a['extra hydrogen [%]']:+.1f} % hydrogen (SOC-corrected)"
    return text + "."

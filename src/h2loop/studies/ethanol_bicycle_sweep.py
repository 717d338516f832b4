"""The chain study's buffer sweep: volume × pressure set-point × reformer tuning, through ``h2loop sweep``.

One sweep file per tuning (written into the study's folder, so that a user can rerun or extend it with
``h2loop sweep``): the scenario ``scenarios/ethanol_bicycle.toml`` with the tuning's four gains and the duration
in ``[set]``, a grid of ``plant.buffer.volume`` × ``controller.buffer.pressure_setpoint``. The outer PI gains scale
with the volume (``controller.buffer.gain_volume``). A design *never starves the stack* when the assist derate
never acts ("derate time [s]" = 0: the buffer stays at or above p_low = 1.5 bar, where the stack gets all the
hydrogen its demand needs).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.atomic import write_text
from ..sweep.dataset import read_results
from ..sweep.driver import run_sweep
from ..sweep.spec import load_sweep
from .ethanol_bicycle_runs import TUNING_KEYS

__all__ = ["run_buffer_sweeps", "minimum_volume", "METRICS", "SCENARIO"]

SCENARIO = ('# The chain ride of the study (as scenarios/ethanol_bicycle.toml): the staircase, its tick scheme\n'
            'params = "ethanol_bicycle"\ndescription = "Ethanol-to-wheel chain on the staircase"\n\n'
            '[simulation]\nduration = 3600.0\nsolver = "cosim"\nlog_interval = 1.0\n')
"""The scenario the sweeps run (written beside their sweep files)."""
METRICS = ("ethanol per km [g/km]", "system efficiency [-]", "max anode CO [ppm]", "min buffer pressure [bar]",
           "derate time [s]", "min PAS derate [-]")


def _sweep_text(scenario: Path, gains, duration, volumes, setpoints, chunk) -> str:
    sets = "\n".join(f'"{k}" = {float(g)!r}' for k, g in zip(TUNING_KEYS, gains, strict=True))
    vals = ", ".join(repr(float(v)) for v in volumes)
    sps = ", ".join(repr(float(v)) for v in setpoints)
    metrics = ", ".join(f'"{m}"' for m in METRICS)
    return (f'scenario = "{scenario.name}"\ndescription = "chain buffer: volume x pressure set-point"\n'
            f'method = "grid"\nchunk_size = {chunk}\n\n[set]\n"simulation.duration" = {float(duration)!r}\n'
            f'{sets}\n\n[vary."plant.buffer.volume"]\nvalues = [{vals}]\n\n'
            f'[vary."controller.buffer.pressure_setpoint"]\nvalues = [{sps}]\n\n[keep]\nmetrics = [{metrics}]\n')


def run_buffer_sweeps(d: Path, tunings: dict, duration, volumes, setpoints, say) -> dict:
    """Run one sweep per tuning into ``d/sweep_<name>``; return ``{tuning: table}`` of the results.

    A table holds ``volume [L]``, ``setpoint [bar]`` and one array per metric of :data:`METRICS`, over the
    designs in grid order (volume major).
    """
    out = {}
    chunk = len(volumes) * len(setpoints)
    chunk = chunk if chunk <= 64 else int(np.ceil(chunk / np.ceil(chunk / 64)))
    scenario = write_text(d / "ethanol_bicycle_scenario.toml", SCENARIO)
    for name, gains in tunings.items():
        slug = name.lower().replace(" ", "")
        path = write_text(d / f"sweep_{slug}.toml", _sweep_text(scenario, gains, duration, volumes,
                                                                   setpoints, chunk))
        say(f"buffer sweep, {name} tuning ({len(volumes) * len(setpoints)} designs of {duration:g} s)")
        report = run_sweep(load_sweep(path), d / f"sweep_{slug}", progress=False, replace=True)
        df = read_results(d / f"sweep_{slug}").sort_values(["plant.buffer.volume",
                                                           "controller.buffer.pressure_setpoint"])
        table = {"volume [L]": 1000.0 * df["plant.buffer.volume"].to_numpy(),
                 "setpoint [bar]": df["controller.buffer.pressure_setpoint"].to_numpy(),
                 "status": df["status"].to_numpy(), "wall [s]": report.wall_s}
        for m in METRICS:
            table[m] = df[f"metric:{m}"].to_numpy(dtype=float) if f"metric:{m}" in df else np.full(len(df), np.nan)
        out[name] = table
    return out


def minimum_volume(tables: dict) -> dict:
    """The smallest volume [L] that never starves the stack: overall, per tuning, per (tuning, set-point)."""
    per, best = {}, None
    for name, t in tables.items():
        ok = (t["status"] == "ok") & (t["derate time [s]"] == 0.0)
        per[name] = {float(sp): _min_or_none(t["volume [L]"][ok & (t["setpoint [bar]"] == sp)])
                     for sp in np.unique(t["setpoint [bar]"])}
        v = _min_or_none(t["volume [L]"][ok])
        per[name]["any"] = v
        if v is not None and (best is None or v < best[0]):
            best = (v, name, float(t["setpoint [bar]"][ok][np.argmin(t["volume [L]"][ok])]))
    return {"overall": best, "per tuning": per}


def _min_or_none(a):
    return float(np.min(a)) if len(a) else None

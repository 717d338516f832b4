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

from ...sweep.dataset import read_results
from ..sweep_case import SweepCase
from .rides import TUNING_KEYS

__all__ = ["sweep_case", "table", "minimum_volume", "slug", "METRICS", "SCENARIO", "SCENARIO_FILE"]

SCENARIO_FILE = "ethanol_bicycle_scenario.toml"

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


def slug(tuning: str) -> str:
    """The tuning's name in file names (``Table 3`` → ``table3``)."""
    return tuning.lower().replace(" ", "")


def sweep_case(tuning: str, gains, setup) -> SweepCase:
    """The sweep of ``tuning`` (its gains: a list, or a function of the runs so far) over ``setup``'s volumes
    and set-points, as a case of the study: ``sweep_<slug>.toml`` beside the scenario, results in
    ``sweep_<slug>/``."""
    n = len(setup.volumes) * len(setup.setpoints)
    chunk = n if n <= 64 else int(np.ceil(n / np.ceil(n / 64)))

    def files(runs):
        g = gains(runs) if callable(gains) else gains
        return {SCENARIO_FILE: SCENARIO, f"sweep_{slug(tuning)}.toml": _sweep_text(
            Path(SCENARIO_FILE), g, setup.sweep_duration, setup.volumes, setup.setpoints, chunk)}

    return SweepCase(f"sweep {tuning}", files, f"sweep_{slug(tuning)}.toml", f"sweep_{slug(tuning)}",
                     f"buffer sweep, {tuning} tuning ({n} designs of {setup.sweep_duration:g} s)")


def table(run) -> dict:
    """The designs of a sweep's run in grid order (volume major): ``volume [L]``, ``setpoint [bar]``,
    ``status``, ``wall [s]`` and one array per metric of :data:`METRICS`."""
    df = read_results(run.folder).sort_values(["plant.buffer.volume", "controller.buffer.pressure_setpoint"])
    out = {"volume [L]": 1000.0 * df["plant.buffer.volume"].to_numpy(),
           "setpoint [bar]": df["controller.buffer.pressure_setpoint"].to_numpy(),
           "status": df["status"].to_numpy(), "wall [s]": run.report.wall_s}
    for m in METRICS:
        out[m] = df[f"metric:{m}"].to_numpy(dtype=float) if f"metric:{m}" in df else np.full(len(df), np.nan)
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

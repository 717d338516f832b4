"""Sweep chunks scored by running reductions: the kept metrics computed inside the loop, no rows logged.

:func:`~.runner.run_chunk` takes this path when the sweep keeps metrics only (no trajectories), the scenario
logs every tick, and every kept metric is one of the system's reductions
(:attr:`~h2loop.systems.base.System.reductions`, e.g. the bicycle's maxima, window means and finals) or
``final/<column>`` of a logged column or a plant output. Those metrics are defined on the samples of every tick,
which is what the loop reduces, so the numbers are the logged path's (to rounding: a sum in another order); a
chunk then holds a few numbers per design instead of every tick's row, and no per-design work is left after the
batch. Any other sweep takes the logged path.
"""

from __future__ import annotations

import numpy as np

from ..sim import batch_reduce
from ..sim.plan import make_plan
from ..sim.reductions import plant_output_labels

__all__ = ["reduction_plan", "reduced_scores"]


def _same(v):
    return v


def reduction_plan(system, scenario, keep) -> dict | None:
    """``{metric: (keys, combine)}`` for ``keep.metrics``, or None when the sweep needs the logged path."""
    if keep.trajectories or keep.metrics is None or system.reductions is None:
        return None
    plan = make_plan(system.plant, system.controllers, scenario)
    if plan.log_every != 1:  # the logged path's metrics would be taken on fewer samples
        return None
    declared = system.reductions(scenario.duration)
    known = set(plan.columns) | set(plant_output_labels(system.plant))
    out = {}
    for metric in keep.metrics:
        if metric in declared:
            out[metric] = declared[metric]
        elif metric.startswith("final/"):
            out[metric] = ((metric.removeprefix("final/"), "final"),), _same
        else:
            return None
        if any(key[0] not in known for key in out[metric][0]):
            return None
    return out


def reduced_scores(system, scenario, metric_plan: dict, pp, cps) -> tuple[dict, np.ndarray, np.ndarray]:
    """``(metrics, status, fail_time)`` of a chunk: each metric an array over the designs (NaN where a design
    failed), each design's status code and failure time [s] (NaN for none)."""
    keys = list(dict.fromkeys(key for ks, _ in metric_plan.values() for key in ks))
    spec: dict = {}
    for key in keys:
        spec.setdefault(key[0], []).append(key[1] if len(key) == 2 else tuple(key[1:]))
    red = batch_reduce(system.plant, system.controllers, scenario, spec, plant_params=pp,
                       controller_params=cps if system.controllers else None)
    with np.errstate(invalid="ignore", divide="ignore"):
        metrics = {m: np.asarray(combine(*(red.values[k] for k in ks)), dtype=float)
                   for m, (ks, combine) in metric_plan.items()}
    return metrics, np.asarray(red.status), np.asarray(red.meta["fail_time [s]"])

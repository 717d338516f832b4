"""One chunk of a sweep: build each design's parameters, run them as one vmapped batch, score each design.

A design whose parameters are out of range is recorded as ``invalid`` with the message and not simulated; one
whose simulation fails (solver failure, NaN) is recorded as ``failed``. Chunks are padded to the full chunk
size (by repeating a valid design) so every chunk has the same shape: one compilation serves the whole sweep,
and a design's numbers do not depend on which chunk it ran in.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax
import numpy as np

from ..core.errors import H2loopError
from ..core.trajectory import Trajectory
from ..run import prepare
from ..sim import batch, stack, status_message
from .bound import all_bound, bound_chunk
from .designs import design_key
from .reduced import reduced_scores, reduction_plan

__all__ = ["run_chunk", "flatten_metrics"]


def flatten_metrics(summary: dict, prefix: str = "") -> dict:
    """Scalar numbers of a (nested) summary dict, keys joined with '/'."""
    out = {}
    for k, v in summary.items():
        key = f"{prefix}/{k}" if prefix else str(k)
        if isinstance(v, dict):
            out.update(flatten_metrics(v, key))
        elif isinstance(v, bool | np.bool_):
            out[key] = float(v)
        elif isinstance(v, int | float | np.number):
            out[key] = float(v)
    return out


def _params_of(system):
    return system.plant.params, tuple(c.params for c in system.controllers)


def _skeleton(system):
    """Plant and controllers without their numbers (the pytree structure, static fields included): what must
    not change between designs of one batch."""
    return jax.tree_util.tree_structure((system.plant, system.controllers))


def _design_params(spec, ref, design):
    """``(params trees, own schedules)`` of one design: through the reference system's binding when every
    varied key is a number of it (no rebuild), else by building the design's system (structural keys)."""
    ref_system, scenario = ref
    params = spec.base.params.with_overrides(design)  # validated once: key, type, range
    if ref_system.binding is not None and all(k in ref_system.binding for k in design):
        pp, cps = ref_system.values_for({k: params[k] for k in design})
        return (pp, cps), None
    system, own = prepare(spec.base, params)
    if _skeleton(system) != _skeleton(ref_system):
        raise H2loopError("this design changes the structure of the system (not only numbers); "
                          "sweep it in separate sweeps")
    changed = [k for k in design if params[k] != spec.base.params[k]]
    if changed and eqx.tree_equal(_params_of(system), _params_of(ref_system)) and eqx.tree_equal(
            (own.signals, own.initial_state), (scenario.signals, scenario.initial_state)):
        raise H2loopError(f"{', '.join(changed)}: the system built with this design is the one built without "
                          "it: with these settings the system does not read it (e.g. a gain of another "
                          "controller type)")
    return _params_of(system), (own.signals, own.initial_state)


def run_chunk(spec, chunk: list[dict], ref=None, reduce: bool = True) -> list[dict]:
    """Simulate ``chunk`` (a list of designs) of sweep ``spec``; return one result row per design.

    ``reduce``: compute the kept metrics inside the loop where the sweep allows it (:mod:`.reduced`); False
    logs every tick and scores the rows (the same numbers, for comparison).
    """
    ref_system, scenario = prepare(spec.base) if ref is None else ref
    fingerprint = spec.fingerprint
    if all_bound(ref_system, chunk):  # only bound numbers vary: stacked in one pass
        rows, valid, trees = bound_chunk(spec, ref_system, chunk, fingerprint)
    else:
        rows, valid, trees = _built_chunk(spec, (ref_system, scenario), chunk, fingerprint)
    if not valid:
        return rows
    pp, cps = trees
    keep = spec.keep
    metric_plan = reduction_plan(ref_system, scenario, keep) if reduce else None
    if metric_plan is not None:  # the metrics computed in the loop: no rows
        metrics_all, status, fail_time = reduced_scores(ref_system, scenario, metric_plan, pp, cps)
        scores = (metrics_all, {})
    else:
        traj = batch(ref_system.plant, ref_system.controllers, scenario, plant_params=pp,
                     controller_params=cps if ref_system.controllers else None)
        status, fail_time = np.asarray(traj.status), traj.meta["fail_time [s]"]
        scores = _batch_scores(ref_system, traj, pp, keep.trajectories)
    for j, i in enumerate(valid):
        row = rows[i]
        code = int(status[j])
        if code:
            t_fail = fail_time[j]
            when = f" at t = {t_fail:g} s" if math.isfinite(t_fail) else ""
            row.update(status="failed", message=f"simulation failed{when}: {status_message(code)}")
            continue
        if scores is not None:
            tj_columns = None
            metrics = {k: float(v[j]) for k, v in scores[0].items()}
        else:
            tj = traj.design(j)
            if ref_system.postprocess is not None:
                tj = ref_system.postprocess(tj)
            tj_columns = tj.columns
            metrics = flatten_metrics(ref_system.summarize(tj)) if ref_system.summarize else {}
            metrics |= {f"final/{k}": float(v[-1]) for k, v in tj.columns.items()}
        if keep.metrics is not None:
            missing = [m for m in keep.metrics if m not in metrics]
            if missing:
                raise H2loopError(f"keep.metrics: unknown metric(s) {missing}; this system gives "
                                  + ", ".join(sorted(metrics)))
            metrics = {m: metrics[m] for m in keep.metrics}
        undefined = [k for k, v in metrics.items() if not math.isfinite(v)]
        if undefined:  # e.g. a SettlingTime of a response that never settles: NaN in the dataset, said here
            row["message"] = f"undefined metric(s) {undefined} (NaN)"
        row.update({f"metric:{k}": v for k, v in metrics.items()})
        for name in keep.trajectories:
            column = scores[1][name][j] if tj_columns is None else tj_columns[name]
            row[f"trajectory:{name}"] = np.asarray(column)[:: keep.every].tolist()
    return rows


def _built_chunk(spec, ref, chunk, fingerprint):
    """``(rows, valid, trees)`` of ``chunk`` design by design (a design may rebuild the system)."""
    ref_system, scenario = ref
    ref_schedule = (scenario.signals, scenario.initial_state)
    ref_tree = jax.tree_util.tree_structure(_params_of(ref_system))
    rows, valid, trees = [], [], []
    for design in chunk:
        row = {"key": design_key(fingerprint, design), **design, "status": "ok", "message": ""}
        try:
            tree, own = _design_params(spec, ref, design)
            if jax.tree_util.tree_structure(tree) != ref_tree:
                raise H2loopError("this design changes the structure of the system (not only numbers); "
                                  "sweep it in separate sweeps")
            # the batch shares one scenario: a design whose default schedules or initial state depend on its
            # parameters (e.g. set-points relative to its own nominal point) cannot run in it
            if own is not None and not eqx.tree_equal(own, ref_schedule):
                raise H2loopError("this design changes the scenario's schedules or initial state (they depend "
                                  "on its parameters); give them explicitly in the scenario's [signals] and "
                                  "[initial] tables")
        except H2loopError as e:
            row.update(status="invalid", message=str(e))
            rows.append(row)
            continue
        valid.append(len(rows))
        trees.append(tree)
        rows.append(row)
    if not valid:
        return rows, valid, None
    trees = trees + [trees[0]] * max(spec.chunk_size - len(trees), 0)
    pp = stack([t[0] for t in trees])
    cps = tuple(stack([t[1][i] for t in trees]) for i in range(len(ref_system.controllers)))
    return rows, valid, (pp, cps)


def _batch_scores(system, traj, pp, keep_columns, block: int = 16):
    """``(metrics, columns)`` of the whole batch by the system's batch hooks, or None without them.

    The hooks run on blocks of ``block`` designs: their temporaries then stay in cache instead of allocating
    arrays of the whole chunk (4-5x faster for the bicycle's 250 designs x 12,001 samples). ``columns`` holds
    only ``keep_columns``.
    """
    if system.summarize_batch is None or (system.postprocess is not None and system.postprocess_batch is None):
        return None
    metrics, kept = {}, {name: [] for name in keep_columns}
    n = int(np.shape(traj.status)[0])
    for b0 in range(0, n, block):
        part = slice(b0, min(b0 + block, n))
        sub = Trajectory({k: np.asarray(v)[part] for k, v in traj.columns.items()}, np.asarray(traj.status)[part],
                         dict(traj.meta))
        if system.postprocess_batch is not None:
            sub = system.postprocess_batch(sub, jax.tree_util.tree_map(lambda a, part=part: np.asarray(a)[part], pp))
        scores = {k: np.asarray(v, dtype=float) for k, v in system.summarize_batch(sub).items()}
        scores |= {f"final/{k}": np.asarray(v, dtype=float)[:, -1] for k, v in sub.columns.items()}
        for k, v in scores.items():
            metrics.setdefault(k, []).append(v)
        for name in keep_columns:
            kept[name].append(np.asarray(sub[name]))
    return ({k: np.concatenate(v) for k, v in metrics.items()},
            {k: np.concatenate(v) for k, v in kept.items()})

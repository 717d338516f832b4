"""Sweeps whose kept metrics are computed inside the loop (h2loop.sweep.reduced) instead of from logged rows.

Oracle: the logged path of the same chunk (every tick's row logged, the outputs evaluated on the samples with
numpy, the metrics taken by the system's ``summarize_batch``): the same metrics to 1e-12.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from h2loop.run import prepare
from h2loop.sweep import load_sweep, read_results, run_sweep
from h2loop.sweep.designs import designs
from h2loop.sweep.reduced import reduction_plan
from h2loop.sweep.runner import run_chunk
from h2loop.systems.bicycle import metric_reductions
from sweep_rows import assert_same_rows

ROOT = Path(__file__).resolve().parents[1]


def _sweep(tmp_path, metrics, duration=41.0, scenario="hung2020_flat.toml"):
    p = tmp_path / "bike.toml"
    p.write_text(f'scenario = "{ROOT / "scenarios" / scenario}"\nmethod = "grid"\nchunk_size = 4\n'
                 f'[set]\n"simulation.duration" = {duration}\n'
                 '[vary."plant.stack.cells"]\nvalues = [12.0, 25.0, 40.0]\n'
                 f"[keep]\nmetrics = {json.dumps(metrics)}\n")
    return load_sweep(p)


def test_bicycle_metrics_in_the_loop_equal_the_logged_path(tmp_path):
    """Oracle: run_chunk's logged path (reduce=False) on the same designs, every metric to 1e-12 relative —
    finals, maxima of outputs the engine does not log (propulsion force, stack power), window means, the flat
    maximum and the speed drop — for 41 s runs (the flat windows covered, the grade windows not)."""
    names = sorted(metric_reductions(41.0)) + ["final/stack current [A]", "final/armature current [A]"]
    assert "mean stack power flat [W]" in names and "speed drop grade 1.7 % [-]" not in names
    spec = _sweep(tmp_path, names)
    ref = prepare(spec.base)
    assert reduction_plan(ref[0], ref[1], spec.keep) is not None
    chunk = designs(spec)
    fast = run_chunk(spec, chunk, ref)
    slow = run_chunk(spec, chunk, ref, reduce=False)
    assert [r["status"] for r in fast] == ["ok"] * 3
    assert_same_rows(fast, slow)


@pytest.mark.slow
def test_speed_drop_over_the_full_staircase_equals_the_logged_path(tmp_path):
    """Oracle: the logged path, on the 120 s slope staircase with PI speed control (the grade windows and the
    speed drops of the reference specification)."""
    names = ["speed drop grade 1.7 % [-]", "speed drop grade 2.6 % [-]", "mean speed grade 2.6 % [m/s]",
             "max speed [m/s]"]
    spec = _sweep(tmp_path, names, 120.0, "hung2020_slope_pi.toml")
    ref = prepare(spec.base)
    fast, slow = run_chunk(spec, designs(spec), ref), run_chunk(spec, designs(spec), ref, reduce=False)
    for a, b in zip(fast, slow, strict=True):
        for k in names:
            np.testing.assert_allclose(a[f"metric:{k}"], b[f"metric:{k}"], rtol=1e-12, err_msg=k)
    assert 0 < fast[-1]["metric:speed drop grade 2.6 % [-]"] < 0.5


def test_sweeps_that_need_rows_take_the_logged_path(tmp_path):
    """Oracle: the rule of h2loop.sweep.reduced (trajectories kept, a metric that is no reduction, a scenario
    logging less often than every tick: the logged path)."""
    spec = _sweep(tmp_path, ["final distance [m]"], 12.0)
    system, scenario = prepare(spec.base)
    assert reduction_plan(system, scenario, spec.keep) is not None
    for keep in (spec.keep.model_copy(update={"trajectories": ["speed [m/s]"]}),
                 spec.keep.model_copy(update={"metrics": ["final distance [m]", "no such metric"]}),
                 spec.keep.model_copy(update={"metrics": None})):
        assert reduction_plan(system, scenario, keep) is None
    import dataclasses

    assert reduction_plan(system, dataclasses.replace(scenario, log_interval=1.0), spec.keep) is None


def test_reduced_sweep_writes_the_same_dataset(tmp_path):
    """Oracle: the dataset written by run_sweep (reduced path) against single logged-path chunks' rows."""
    spec = _sweep(tmp_path, ["final distance [m]", "max propulsion force [N]"], 12.0)
    run_sweep(spec, tmp_path / "out", progress=False)
    df = read_results(tmp_path / "out").sort_values("plant.stack.cells")
    slow = run_chunk(spec, designs(spec), prepare(spec.base), reduce=False)
    np.testing.assert_allclose(df["metric:final distance [m]"], [r["metric:final distance [m]"] for r in slow],
                               rtol=1e-12)
    np.testing.assert_allclose(df["metric:max propulsion force [N]"],
                               [r["metric:max propulsion force [N]"] for r in slow], rtol=1e-12)

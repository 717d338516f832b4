"""The chain's buffer sweep (sweeps/ethanol_bicycle_buffer.toml) scored by running reductions in the loop.

Oracle: the logged path of the same chunk (every tick's row logged, the chain's outputs evaluated on the samples
with numpy, the metrics taken by the system's ``summarize``): the same metrics to 1e-12.
"""

from pathlib import Path

from h2loop.run import prepare
from h2loop.sweep import load_sweep
from h2loop.sweep.designs import designs
from h2loop.sweep.reduced import reduction_plan
from h2loop.sweep.runner import run_chunk
from h2loop.systems.ethanol_bicycle_report import metric_reductions
from sweep_rows import assert_same_rows

SWEEP = Path(__file__).resolve().parents[1] / "sweeps" / "ethanol_bicycle_buffer.toml"


def test_buffer_sweep_metrics_in_the_loop_equal_the_logged_path():
    """Oracle: run_chunk's logged path (reduce=False), every kept metric and every other reducible summary
    metric to 1e-12 relative, over 130 s (the first climb): a 4 L buffer at 1.6 bar derates (derate time > 0,
    min derate < 1), a 20 L one at 2.4 bar does not."""
    over = {"set.simulation.duration": 130.0, "chunk_size": 2, "vary.plant.buffer.volume.start": 0.004,
            "vary.plant.buffer.volume.stop": 0.02, "vary.plant.buffer.volume.num": 2,
            "vary.controller.buffer.pressure_setpoint.start": 1.6,
            "vary.controller.buffer.pressure_setpoint.stop": 2.4, "vary.controller.buffer.pressure_setpoint.num": 2}
    names = sorted(metric_reductions(130.0))
    spec = load_sweep(SWEEP, over | {"keep.metrics": names})
    ref = prepare(spec.base)
    assert reduction_plan(ref[0], ref[1], spec.keep) is not None
    chunk = [d for d in designs(spec) if (d["plant.buffer.volume"] < 0.01) == (
        d["controller.buffer.pressure_setpoint"] < 2.0)]
    fast = run_chunk(spec, chunk, ref)
    slow = run_chunk(spec, chunk, ref, reduce=False)
    assert [r["status"] for r in fast] == ["ok"] * 2
    assert fast[0]["metric:derate time [s]"] > 0 and fast[0]["metric:min PAS derate [-]"] < 1.0
    assert fast[1]["metric:derate time [s]"] == 0.0
    assert_same_rows(fast, slow)

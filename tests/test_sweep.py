"""Design sweeps: designs, results equal to single runs, resumption after kill -9, failures recorded, and the
same numbers bit for bit from a Dask cluster (2 worker processes on loopback), also when a worker is killed.

Oracles: single ``simulate`` runs of each design; set arithmetic on design keys (every design once, none
recomputed); bitwise equality between backends.
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import h2loop
from h2loop.cli.main import main
from h2loop.run import prepare
from h2loop.sweep import load_sweep, read_results, run_sweep
from h2loop.sweep.designs import design_key, designs
from h2loop.sweep.runner import run_chunk

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "sweeps" / "first_order_pi_gains.toml"


def _write_sweep(tmp_path, body, name="s.toml"):
    p = tmp_path / name
    p.write_text(f'scenario = "{ROOT / "scenarios" / "first_order_pi.toml"}"\n' + body)
    return p


def test_grid_and_samples(tmp_path):
    spec = load_sweep(SWEEP)
    ds = designs(spec)
    assert len(ds) == 30 and ds[0] == {"controller.kp": 0.25, "controller.ki": 0.05}
    keys = {design_key(spec.fingerprint, d) for d in ds}
    assert len(keys) == 30
    lhs = load_sweep(_write_sweep(tmp_path, 'method = "lhs"\nsamples = 50\nseed = 3\n'
                                  '[vary."controller.kp"]\nlow = 0.1\nhigh = 2.0\n'
                                  '[vary."controller.ki"]\nlow = 0.01\nhigh = 1.0\nlog = true\n'))
    d = pd.DataFrame(designs(lhs))
    # Latin hypercube: each of the 50 equal strata of each axis holds exactly one sample
    strata = np.floor((d["controller.kp"] - 0.1) / 1.9 * 50).astype(int)
    assert sorted(strata) == list(range(50))
    assert d["controller.ki"].between(0.01, 1.0).all() and designs(lhs) == designs(lhs)


def test_sweep_results_equal_single_runs(tmp_path):
    spec = load_sweep(SWEEP)
    rep = run_sweep(spec, tmp_path / "o", progress=False)
    assert rep.total == rep.computed == 30 and rep.failed == 0
    df = read_results(tmp_path / "o").set_index("key")
    assert len(df) == 30 and df.index.is_unique
    for d in designs(spec)[::7]:
        system, scenario = prepare(spec.base, spec.base.params.with_overrides(d))
        tr = h2loop.simulate(system.plant, system.controllers, scenario)
        m = system.summarize(tr)
        row = df.loc[design_key(spec.fingerprint, d)]
        assert row["metric:ISE"] == pytest.approx(m["ISE"], rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(row["trajectory:output [-]"], tr["output [-]"][::20], rtol=1e-12)


def test_failed_and_invalid_designs_are_recorded(tmp_path):
    p = _write_sweep(tmp_path, 'chunk_size = 4\n[vary."plant.time_constant"]\nvalues = [5.0, 1e-6]\n'
                     '[vary."controller.u_min"]\nvalues = [-10.0, 20.0]\n')
    rep = run_sweep(load_sweep(p), tmp_path / "o", progress=False)
    df = read_results(tmp_path / "o")
    st = dict(zip(zip(df["plant.time_constant"], df["controller.u_min"], strict=True), df["status"], strict=True))
    assert st == {(5.0, -10.0): "ok", (1e-6, -10.0): "failed", (5.0, 20.0): "invalid", (1e-6, 20.0): "invalid"}
    assert "NaN or infinite" in df[df.status == "failed"]["message"].iloc[0]
    assert "controller.u_min" in df[df.status == "invalid"]["message"].iloc[0]
    assert (rep.failed, rep.invalid) == (1, 2)


def test_resume_after_kill_9_recomputes_nothing(tmp_path):
    out = tmp_path / "o"
    p = _write_sweep(tmp_path, 'chunk_size = 2\n[vary."controller.kp"]\nstart = 0.5\nstop = 3.0\nnum = 20\n')
    proc = subprocess.Popen([sys.executable, "-m", "h2loop.cli.main", "sweep", str(p), "--out", str(out),
                             "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=os.environ | {"H2LOOP_CACHE_DIR": "off"})
    deadline = time.time() + 120
    while time.time() < deadline and len(list((out / "results").glob("part-*.parquet"))) < 2:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = {q.name: q.read_bytes() for q in (out / "results").glob("part-*.parquet")}
    assert 2 <= len(before) < 10, "the kill must land mid-sweep"
    n_done = len(read_results(out))
    rep = run_sweep(load_sweep(p), out, progress=False)
    assert rep.skipped == n_done and rep.computed == 20 - n_done
    after = {q.name: q.read_bytes() for q in (out / "results").glob("part-*.parquet")}
    assert all(after[k] == v for k, v in before.items())  # nothing rewritten
    df = read_results(out)
    assert len(df) == 20 and df["key"].is_unique


def test_bad_sweep_files_exit_2_and_write_nothing(tmp_path, capsys):
    cases = [('[vary."controller.kpp"]\nvalues = [1.0]\n', "did you mean 'controller.kp'"),
             ('[vary."controller.kp"]\nvalues = [1e9]\n', "controller.kp = 1000000000.0 is out of range"),
             ('method = "lhs"\n[vary."controller.kp"]\nlow = 1.0\nhigh = 2.0\n', "needs 'samples'"),
             ('chunk_size = 0\n[vary."controller.kp"]\nvalues = [1.0]\n', "chunk_size"),
             ('[vary."controller.kp"]\nvalus = [1.0]\n', "did you mean 'vary.controller.kp.values'"),
             ('[vary."controller.kp"]\nvalues = [1.0]\n[keep]\nmetrics = ["ISEE"]\n', "ISEE")]
    for i, (body, hint) in enumerate(cases):
        p = _write_sweep(tmp_path, body, f"bad{i}.toml")
        out = tmp_path / f"o{i}"
        code = main(["sweep", str(p), "--out", str(out), "--no-progress"])
        err = capsys.readouterr().err
        assert code == 2 and hint in err and "Traceback" not in err, (body, err)
        assert not (out / "results").exists() or not list((out / "results").iterdir()), body


def test_summary_and_plots(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["sweep", str(SWEEP), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["sweep", "summary", str(out), "--best", "ISE", "-n", "3"]) == 0
    text = capsys.readouterr().out
    assert "30 designs recorded" in text and "controller.kp" in text
    assert main(["sweep", "plot", str(out), "--metric", "ISE", "--x", "controller.kp", "--y",
                 "controller.ki"]) == 0
    assert (out / "heatmap_ISE.png").stat().st_size > 1000 and (out / "parallel_ISE.png").exists()
    assert main(["sweep", "summary", str(out), "--best", "ISF"]) == 2
    assert "did you mean 'ISE'" in capsys.readouterr().err


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as c, distributed.Client(c) as client:
        yield c, client


def test_dask_equals_local_bit_for_bit(tmp_path, cluster):
    c, _ = cluster
    spec = load_sweep(SWEEP)
    run_sweep(spec, tmp_path / "local", progress=False)
    run_sweep(spec, tmp_path / "dask", backend="dask", scheduler=c.scheduler_address, progress=False)
    a = read_results(tmp_path / "local").sort_values("key").reset_index(drop=True)
    b = read_results(tmp_path / "dask").sort_values("key").reset_index(drop=True)
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_killing_a_dask_worker_loses_nothing(tmp_path, cluster):
    c, client = cluster
    p = _write_sweep(tmp_path, 'chunk_size = 1\n[vary."controller.kp"]\nstart = 0.5\nstop = 3.0\nnum = 16\n')
    out = tmp_path / "o"
    result = {}
    t = threading.Thread(target=lambda: result.update(rep=run_sweep(
        load_sweep(p), out, backend="dask", scheduler=c.scheduler_address, progress=False)))
    t.start()
    deadline = time.time() + 120
    while time.time() < deadline and not list((out / "results").glob("part-*.parquet")):
        time.sleep(0.02)
    pids = list(client.run(os.getpid).values())
    os.kill(pids[0], signal.SIGKILL)
    assert len(list((out / "results").glob("part-*.parquet"))) < 16, "the kill must land mid-sweep"
    t.join(timeout=300)
    assert "rep" in result, "the sweep did not finish after a worker was killed"
    df = read_results(out)
    assert len(df) == 16 and df["key"].is_unique and (df["status"] == "ok").all()
    assert len(list((out / "results").glob("part-*.parquet"))) == 16


def test_a_design_that_changes_the_structure_is_recorded_invalid(tmp_path):
    """Switching the controller type changes the compiled loop: such designs are invalid in one sweep."""
    p = tmp_path / "s.toml"
    p.write_text(f'scenario = "{ROOT / "scenarios" / "maghfiroh2020_noload_100.toml"}"\n'
                 '[set]\n"simulation.duration" = 5.0\n[vary."controller.type"]\nvalues = ["fuzzy_pid", "pid"]\n')
    run_sweep(load_sweep(p), tmp_path / "o", progress=False)
    df = read_results(tmp_path / "o").set_index("controller.type")
    assert df.loc["fuzzy_pid", "status"] == "ok"
    assert df.loc["pid", "status"] == "invalid" and "structure" in df.loc["pid", "message"]


def test_a_key_the_system_does_not_read_is_recorded_invalid(tmp_path):
    """With a PID speed loop the LQR's gains are not read: each such design would build the reference system
    again and silently give its numbers (oracle: the reference system itself, rebuilt); recorded invalid, while
    a design equal to the base value stays ok."""
    p = tmp_path / "s.toml"
    p.write_text(f'scenario = "{ROOT / "scenarios" / "maghfiroh2020_noload_100.toml"}"\nchunk_size = 2\n'
                 '[set]\n"simulation.duration" = 2.0\n"controller.type" = "pid"\n'
                 '[vary."controller.lqr.k1"]\nvalues = [0.5, 0.7]\n')
    spec = load_sweep(p)
    base = spec.base.params["controller.lqr.k1"]
    rows = run_chunk(spec, [{"controller.lqr.k1": 0.7}, {"controller.lqr.k1": base}])
    assert rows[0]["status"] == "invalid" and "does not read it" in rows[0]["message"], rows[0]
    assert rows[1]["status"] == "ok", rows[1]


def test_a_design_whose_default_schedules_depend_on_it_is_recorded_invalid(tmp_path):
    """The reformer's default set-points are relative to its own nominal outputs, which a tube diameter
    changes: such a design cannot share the batch's scenario and is recorded invalid, not run with the
    reference design's schedules (oracle: the scenario each design would get on its own)."""
    scen = tmp_path / "reformer.toml"
    scen.write_text('params = "garcia2012"\n[controller]\nstructure = 1\n'
                    '[simulation]\nduration = 2.0\nsolver = "rosenbrock"\nrtol = 1e-6\natol = 1e-10\n')
    p = tmp_path / "s.toml"
    p.write_text(f'scenario = "{scen}"\nchunk_size = 2\n[vary."plant.tube_diameter"]\nvalues = [0.10, 0.12]\n')
    run_sweep(load_sweep(p), tmp_path / "o", progress=False)
    df = read_results(tmp_path / "o").set_index("plant.tube_diameter")
    assert df.loc[0.10, "status"] == "ok"
    assert df.loc[0.12, "status"] == "invalid" and "schedules" in df.loc[0.12, "message"]


def test_bicycle_sweep_by_batch_hooks_equals_single_runs(tmp_path):
    """Oracle: single ``simulate`` runs with the per-design postprocess and summary. The sweep scores the
    bicycle's designs through the system's batch hooks (blocks of designs at once); the numbers must agree."""
    p = tmp_path / "bike.toml"
    p.write_text(f'scenario = "{ROOT / "scenarios" / "hung2020_flat.toml"}"\nmethod = "grid"\nchunk_size = 20\n'
                 '[set]\n"simulation.duration" = 4.0\n'
                 '[vary."plant.stack.cells"]\nvalues = [12.0, 25.0, 40.0]\n'
                 '[vary."plant.stack.fuel_pressure"]\nvalues = [1.0, 3.5]\n'
                 '[keep]\nmetrics = ["final distance [m]", "max propulsion force [N]", "max stack power [W]",'
                 ' "final/stack current [A]"]\ntrajectories = ["propulsion force [N]"]\nevery = 50\n')
    spec = load_sweep(p)
    rep = run_sweep(spec, tmp_path / "o", progress=False)
    assert rep.computed == 6 and rep.failed == 0
    df = read_results(tmp_path / "o").set_index("key")
    for d in designs(spec):
        system, scenario = prepare(spec.base, spec.base.params.with_overrides(d))
        assert system.summarize_batch is not None
        tr = system.postprocess(h2loop.simulate(system.plant, system.controllers, scenario))
        m = system.summarize(tr)
        row = df.loc[design_key(spec.fingerprint, d)]
        for key in ("final distance [m]", "max propulsion force [N]", "max stack power [W]"):
            assert row[f"metric:{key}"] == pytest.approx(m[key], rel=1e-12)
        assert row["metric:final/stack current [A]"] == pytest.approx(tr["stack current [A]"][-1], rel=1e-12)
        np.testing.assert_allclose(row["trajectory:propulsion force [N]"], tr["propulsion force [N]"][::50],
                                   rtol=1e-12)

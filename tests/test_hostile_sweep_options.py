"""Sweep files and sweep folders as a careless user names them: ``--set`` of a ``[vary."KEY"]`` or ``[set]``
entry, options that a method would silently ignore, a misspelt method, and ``sweep summary``/``sweep plot``
pointed at something that is not a sweep folder.

Oracles: the CLI contract (exit 2, one ``h2loop: error:`` line naming the key, nothing written, no line printed
before the error); the number of designs a sweep declares (a grid of ``num`` points per axis has their product).
"""

from pathlib import Path

import pytest

from h2loop.cli.main import main
from h2loop.sweep import load_sweep
from h2loop.sweep.designs import designs

ROOT = Path(__file__).resolve().parents[1]


def _sweep(tmp_path, body):
    p = tmp_path / "s.toml"
    p.write_text(f'scenario = "{ROOT / "scenarios" / "first_order_pi.toml"}"\n' + body)
    return p


GRID = '[vary."controller.kp"]\nstart = 0.5\nstop = 2.0\nnum = 4\n[vary."controller.ki"]\nvalues = [0.1, 0.2]\n'
LHS = 'method = "lhs"\nsamples = 5\n[vary."controller.kp"]\nlow = 0.5\nhigh = 2.0\n'


def _one_line(capsys, code, hint):
    io = capsys.readouterr()
    assert code == 2 and io.err.startswith("h2loop: error: ") and len(io.err.strip().splitlines()) == 1, io.err
    assert hint in io.err and "Traceback" not in io.err, io.err
    assert not io.out.strip(), io.out  # nothing printed before the error
    return io.err


@pytest.mark.parametrize("item,count", [
    ("vary.controller.kp.num=3", 6),  # the dotted key of [vary."controller.kp"], then its field
    ('vary."controller.kp".num=5', 10),  # the same in TOML's quoted form
    ("vary.controller.ki.values=[0.1, 0.2, 0.3]", 12),
    ("set.simulation.duration=2.0", 8),  # [set]'s key is a dotted scenario key too
])
def test_set_reaches_the_tables_named_by_dotted_keys(item, count, tmp_path):
    from h2loop.io import parse_overrides

    overrides = parse_overrides([item])
    spec = load_sweep(_sweep(tmp_path, GRID), overrides)
    assert len(designs(spec)) == count
    if item.startswith("set."):
        assert spec.base.scenario.duration == 2.0


@pytest.mark.parametrize("body,item,hint", [
    (GRID, "vary.controller.kp.num=0", "vary.controller.kp.num = 0 is out of range: valid is >= 1"),
    (GRID, "vary.controller.kp.nmu=3", "unknown key 'vary.controller.kp.nmu'; did you mean 'vary.controller.kp.num'"),
    (GRID, "vary.controller.kp=5", "vary.controller.kp = 5 must be a table"),
    (GRID, "vary.controller.kpp.num=3", "did you mean 'controller.kp'"),
    (GRID, "set.simulation.duration=abc", "simulation.duration = 'abc' is not a number"),
    (GRID, "method=foo", "method = 'foo' is out of range: valid is one of 'grid', 'lhs' or 'random'"),
    (GRID, "samples=5", "'samples' and 'seed' are for method \"lhs\" or \"random\""),
    (GRID, "seed=3", "'samples' and 'seed' are for method \"lhs\" or \"random\""),
    (GRID, "vary.controller.kp.low=1.0", "vary.controller.kp: method 'grid' does not take ['low']"),
    (LHS, "vary.controller.kp.num=3", "vary.controller.kp: method 'lhs' does not take ['num']; it takes low, high"),
    (LHS, "seed=-1", "seed = -1 is out of range: valid is >= 0"),
])
def test_mistakes_in_a_sweep_are_named_before_anything_runs(body, item, hint, tmp_path, capsys):
    out = tmp_path / "o"
    _one_line(capsys, main(["sweep", str(_sweep(tmp_path, body)), "--out", str(out), "--no-progress", "--set",
                            item]), hint)
    assert not out.exists()


@pytest.mark.parametrize("tool", [["summary", "--best", "ISE"], ["plot", "--metric", "ISE", "--x", "a", "--y", "b"]])
def test_summary_and_plot_of_something_that_is_not_a_sweep_folder(tool, tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    (tmp_path / "empty").mkdir()
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("my notes")
    cases = [("", "the sweep folder is '' (an empty name)"), (str(tmp_path / "none"), "does not exist"),
             (str(tmp_path / "file"), "is not a folder"), (str(tmp_path / "empty"), "is not a sweep folder"),
             (str(tmp_path / "mine"), "is not a sweep folder (no sweep.json)")]
    for folder, hint in cases:
        _one_line(capsys, main(["sweep", tool[0], folder, *tool[1:]]), hint)
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == ["notes.txt"]  # nothing written there


def test_a_chunk_too_large_to_hold_is_refused_with_the_largest_that_fits(tmp_path, capsys):
    """Oracle: the documented limit :data:`h2loop.sweep.driver.MAX_CHUNK_VALUES` and the count by hand: 1e5 s
    logged every 0.1 s is 1e6 + 1 rows of 6 columns per design, so at most 2e9 // 6000006 = 333 designs a chunk
    (1000 asked XLA for 48 GB and died with RESOURCE_EXHAUSTED); a chunk is never larger than the sweep (8
    designs of the same length pass)."""
    head = 'chunk_size = 1000\n[set]\n"simulation.duration" = 1e5\n'
    p = _sweep(tmp_path, head + GRID.replace("num = 4", "num = 400"))
    out = tmp_path / "o"
    _one_line(capsys, main(["sweep", str(p), "--out", str(out), "--no-progress"]),
              "chunk_size = 1000 is out of range: valid is at most 333 designs here")
    assert not out.exists()
    from h2loop.sweep.driver import _check_keep

    _check_keep(load_sweep(_sweep(tmp_path, head + GRID)), 8)


def test_out_of_memory_is_one_line(tmp_path, capsys, monkeypatch):
    """Oracle: the CLI contract; XLA's error text as jax raises it when an allocation fails."""
    import jax

    import h2loop.run

    def exhausted(*a, **k):
        raise jax.errors.JaxRuntimeError("RESOURCE_EXHAUSTED: Out of memory allocating 480000000048 bytes.")

    monkeypatch.setattr(h2loop.run, "run_spec", exhausted)
    out = tmp_path / "o"
    code = main(["run", str(ROOT / "scenarios" / "first_order_pi.toml"), "--out", str(out)])
    err = _one_line(capsys, code, "h2loop: error: out of memory (Out of memory allocating 480000000048 bytes.)")
    assert "lower chunk_size" in err and not out.exists()


def test_a_large_chunk_that_logs_nothing_is_not_refused(tmp_path):
    """Oracle: the count by hand. The bicycle's 30,000 s ride at 10 ms ticks logs 3e6 + 1 rows of 12 columns per
    design, so 125 designs a chunk would hold 4.5e9 values (over :data:`h2loop.sweep.driver.MAX_CHUNK_VALUES`) on
    the logged path; keeping only metrics that the loop reduces (:mod:`h2loop.sweep.reduced`) logs no rows and the
    same chunk passes. Keeping a trajectory column takes the logged path and is refused."""
    from h2loop.core.errors import ParameterError
    from h2loop.sweep.driver import _check_keep

    body = (f'scenario = "{ROOT / "scenarios" / "hung2020_flat.toml"}"\nchunk_size = 125\n'
            '[set]\n"simulation.duration" = 30000.0\n[vary."plant.stack.cells"]\nvalues = [20.0, 30.0]\n')
    p = tmp_path / "s.toml"
    p.write_text(body + '[keep]\nmetrics = ["final distance [m]", "max speed [m/s]"]\n')
    _check_keep(load_sweep(p), 10_000)
    p.write_text(body + '[keep]\nmetrics = ["final distance [m]"]\ntrajectories = ["speed [m/s]"]\n')
    with pytest.raises(ParameterError, match="chunk_size"):
        _check_keep(load_sweep(p), 10_000)

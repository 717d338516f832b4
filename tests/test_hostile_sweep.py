"""Sweep folders under hostile use: one sweep per folder (another sweep, an edited scenario, a concurrent
writer refused; ``--replace`` discards), damaged part files set aside and recomputed, summary and plot reading
the good parts, and the command line's options checked before anything runs.

Oracles: set arithmetic on design keys (every design exactly once, each of the sweep's own designs); byte
equality of the parts kept; the CLI contract (exit 2, one line, nothing written).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from h2loop.cli.main import main
from h2loop.sweep import load_sweep, read_results, run_sweep
from h2loop.sweep.designs import design_key, designs

ROOT = Path(__file__).resolve().parents[1]


def _sweep(tmp_path, body, name="s.toml", scenario=None):
    p = tmp_path / name
    scen = scenario or ROOT / "scenarios" / "first_order_pi.toml"
    p.write_text(f'scenario = "{scen}"\nchunk_size = 2\n[set]\n"simulation.duration" = 4.0\n' + body)
    return p


KP = '[vary."controller.kp"]\nvalues = [0.5, 1.0, 1.5, 2.0]\n'
KI = '[vary."controller.ki"]\nvalues = [0.1, 0.2, 0.3]\n'


def _one_line(capsys, code, hint):
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("h2loop: error: ") and len(err.strip().splitlines()) == 1, err
    assert hint in err and "Traceback" not in err, err
    return err


def _keys_of(p):
    spec = load_sweep(p)
    return {design_key(spec.fingerprint, d) for d in designs(spec)}


def test_another_sweep_into_a_used_folder_is_refused_or_replaced(tmp_path, capsys):
    a, b = _sweep(tmp_path, KP, "a.toml"), _sweep(tmp_path, KI, "b.toml")
    out = tmp_path / "o"
    assert main(["sweep", str(a), "--out", str(out), "--no-progress"]) == 0
    parts = {p.name: p.read_bytes() for p in (out / "results").iterdir()}
    capsys.readouterr()
    _one_line(capsys, main(["sweep", str(b), "--out", str(out), "--no-progress"]), "belongs to another sweep")
    assert {p.name: p.read_bytes() for p in (out / "results").iterdir()} == parts
    assert json.loads((out / "sweep.json").read_text())["sweep file"] == str(a)
    assert main(["sweep", str(b), "--out", str(out), "--no-progress", "--replace"]) == 0
    df = read_results(out)
    assert set(df["key"]) == _keys_of(b) and df["key"].is_unique and len(df) == 3


def test_an_edited_scenario_or_range_is_refused(tmp_path, capsys):
    scen = tmp_path / "scen.toml"
    scen.write_text((ROOT / "scenarios" / "first_order_pi.toml").read_text())
    p = _sweep(tmp_path, KP, scenario=scen)
    out = tmp_path / "o"
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    scen.write_text(scen.read_text().replace("gain = 2.0", "gain = 2.5"))
    _one_line(capsys, main(["sweep", str(p), "--out", str(out), "--no-progress"]),
              "its scenario or the overrides changed")
    _one_line(capsys, main(["sweep", str(p), "--out", str(out), "--no-progress", "--set", "keep.every=2"]),
              "belongs to another sweep")
    narrower = _sweep(tmp_path, KP.replace(", 2.0", ""), "narrower.toml", scenario=scen)
    _one_line(capsys, main(["sweep", str(narrower), "--out", str(out), "--no-progress"]),
              "belongs to another sweep (it holds another sweep")
    assert len(read_results(out)) == 4
    # the same sweep again (another chunk size is the same sweep): nothing recomputed, every design once
    scen.write_text(scen.read_text().replace("gain = 2.5", "gain = 2.0"))
    assert main(["sweep", str(p), "--out", str(out), "--no-progress", "--set", "chunk_size=3"]) == 0
    assert "4 already done, 0 computed" in capsys.readouterr().out
    assert len(read_results(out)) == 4


def test_a_second_writer_is_refused_and_a_stale_lock_taken_over(tmp_path, capsys):
    p = _sweep(tmp_path, KP)
    out = tmp_path / "o"
    out.mkdir()
    (out / ".lock").write_text(f"{os.getpid()} {os.uname().nodename}\n")  # a live writer: this process
    _one_line(capsys, main(["sweep", str(p), "--out", str(out), "--no-progress"]), f"(pid {os.getpid()} on")
    assert sorted(q.name for q in out.iterdir()) == [".lock"]
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / ".lock").write_text(f"{dead.pid} {os.uname().nodename}\n")
    # and a temporary part left by that killed writer (the name atomic writes give: pid, host hash, random)
    from h2loop.io.atomic import _HOST

    (out / "results").mkdir()
    stale = out / "results" / f".part-0123456789abcdef.parquet.{dead.pid}-{_HOST}-00000000.tmp"
    stale.write_bytes(b"PAR1 half")
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    assert not (out / ".lock").exists() and len(read_results(out)) == 4
    assert not stale.exists() and not list((out / "results").glob(".*"))


def test_a_non_sweep_folder_is_not_used(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    _one_line(capsys, main(["sweep", str(_sweep(tmp_path, KP)), "--out", str(out), "--no-progress", "--replace"]),
              "not an h2loop sweep (notes.txt)")
    assert sorted(q.name for q in out.iterdir()) == ["notes.txt"]


def _damage(out, how, other=None):
    parts = sorted((out / "results").glob("part-*.parquet"))
    victim = parts[0]
    if how == "truncated":
        victim.write_bytes(victim.read_bytes()[: victim.stat().st_size // 2])
    elif how == "empty":
        victim.write_bytes(b"")
    elif how == "garbage":
        victim.write_bytes(b"PAR1" + os.urandom(300))
    elif how == "foreign":  # another sweep's valid part, under its own name
        src = sorted((other / "results").glob("part-*.parquet"))[0]
        (out / "results" / src.name).write_bytes(src.read_bytes())
        return src.name
    elif how == "renamed":  # a valid part under a name that is not its designs' hash
        victim.rename(out / "results" / "part-0000000000000000.parquet")
        return "part-0000000000000000.parquet"
    return victim.name


@pytest.mark.parametrize("how", ["truncated", "empty", "garbage", "foreign", "renamed"])
def test_a_damaged_part_is_skipped_by_readers_then_set_aside_and_recomputed(how, tmp_path, capsys):
    p = _sweep(tmp_path, KP)
    out = tmp_path / "o"
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    other = tmp_path / "other"
    if how == "foreign":
        assert main(["sweep", str(_sweep(tmp_path, KI, "b.toml")), "--out", str(other), "--no-progress"]) == 0
    bad = _damage(out, how, other)
    capsys.readouterr()
    assert main(["sweep", "summary", str(out), "--best", "ISE", "-n", "2"]) == 0
    io = capsys.readouterr()
    assert f"skipped 1 damaged part file(s): {bad}" in io.err and "Traceback" not in io.err
    assert f"{4 if how == 'foreign' else 2} designs recorded" in io.out
    assert main(["sweep", "plot", str(out), "--metric", "ISE", "--x", "controller.kp", "--y",
                 "controller.kp"]) == 0
    assert "skipped 1 damaged part file(s)" in capsys.readouterr().err
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    io = capsys.readouterr()
    assert f"{bad}:" in io.err and "set aside as corrupt/" in io.err
    assert (out / "corrupt" / bad).exists()
    df = read_results(out)
    assert set(df["key"]) == _keys_of(p) and df["key"].is_unique


def test_cli_options_are_checked_before_anything_runs(tmp_path, capsys):
    p = _sweep(tmp_path, KP)
    out = tmp_path / "o"
    cases = [(["--workers", "-3"], "--workers = -3 is out of range: valid is a whole number in [1, 1024]"),
             (["--workers", "0"], "--workers = 0"),
             (["--scheduler", "nonsense"], "--scheduler = 'nonsense' is out of range: valid is an address tcp://"),
             (["--scheduler", "tcp://127.0.0.1:notaport"], "--scheduler"),
             (["--scheduler", "tcp://127.0.0.1:1"], "cannot reach a scheduler there")]
    for extra, hint in cases:
        _one_line(capsys, main(["sweep", str(p), "--out", str(out), "--no-progress", *extra]), hint)
        assert not out.exists(), extra  # no stray sweep.json
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    for n in ("-28", "0"):
        _one_line(capsys, main(["sweep", "summary", str(out), "--best", "ISE", "-n", n]), f"-n = {n}")
    _one_line(capsys, main(["sweep", "plot", str(out), "--metric", "ISE", "--x", "controller.kpp", "--y",
                            "controller.kp"]), "did you mean 'controller.kp'")
    _one_line(capsys, main(["sweep", "summary", str(tmp_path / "nothing"), "--best", "ISE"]), "does not exist")


def test_a_failing_first_chunk_leaves_no_folder(tmp_path, capsys, monkeypatch):
    """keep.metrics is known only once a design has run: the error leaves neither sweep.json nor results."""
    p = _sweep(tmp_path, KP + '[keep]\nmetrics = ["ISEE"]\n')
    _one_line(capsys, main(["sweep", str(p), "--out", str(tmp_path / "o"), "--no-progress"]), "ISEE")
    assert not (tmp_path / "o").exists()


def test_run_sweep_api_checks_workers_and_backend(tmp_path):
    from h2loop.core.errors import H2loopError

    spec = load_sweep(_sweep(tmp_path, KP))
    for kw in ({"workers": -3}, {"workers": 2.5}, {"backend": "cloud"}):
        with pytest.raises(H2loopError):
            run_sweep(spec, tmp_path / "o", progress=False, **kw)
    assert not (tmp_path / "o").exists()


def test_a_full_disk_mid_sweep_keeps_whole_parts_and_a_rerun_finishes(tmp_path, capsys, monkeypatch):
    import errno

    import h2loop.sweep.local as local

    p = _sweep(tmp_path, KP)
    out = tmp_path / "o"
    real, calls = local.write_part, []

    def second_fails(*a, **k):
        calls.append(1)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(*a, **k)

    monkeypatch.setattr(local, "write_part", second_fails)
    _one_line(capsys, main(["sweep", str(p), "--out", str(out), "--no-progress"]), "No space left on device")
    assert len(read_results(out)) == 2 and not list((out / "results").glob(".*"))
    assert not (out / ".lock").exists()
    monkeypatch.undo()
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    assert "2 already done, 2 computed" in capsys.readouterr().out
    df = read_results(out)
    assert set(df["key"]) == _keys_of(p) and df["key"].is_unique


def test_an_edited_table_file_is_refused(tmp_path, capsys):
    """Oracle: the one-sweep-per-folder contract extended to the files a scenario reads: the scenario text is
    unchanged, only the CSV its reference signal reads is edited, and the reused folder refuses; the file
    restored byte for byte, the folder is the sweep's again (nothing recomputed)."""
    table = tmp_path / "ref.csv"
    table.write_text("time [s],reference [-]\n0,0\n1,1\n40,1\n")
    scen = tmp_path / "scen.toml"
    text = (ROOT / "scenarios" / "first_order_pi.toml").read_text()
    head, _, rest = text.partition("[signals.reference]")
    scen.write_text(head + '[signals.reference]\nkind = "table"\nfile = "ref.csv"\ncolumn = "reference [-]"\n\n'
                    + rest[rest.index("[signals.disturbance]"):])
    p = _sweep(tmp_path, KP, scenario=scen)
    out = tmp_path / "o"
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    original = table.read_bytes()
    table.write_text("time [s],reference [-]\n0,0\n1,1.5\n40,1.5\n")
    _one_line(capsys, main(["sweep", str(p), "--out", str(out), "--no-progress"]),
              "its scenario or the overrides changed")
    table.write_bytes(original)
    capsys.readouterr()
    assert main(["sweep", str(p), "--out", str(out), "--no-progress"]) == 0
    assert "4 already done, 0 computed" in capsys.readouterr().out


def test_an_edited_route_file_changes_the_fingerprint_and_the_folder_refuses(tmp_path):
    """Oracle: the fingerprint hashes the route file's bytes (hybrid bicycle on a user route): the same bytes
    (rewritten, new mtime) keep it, one changed elevation changes it, and a folder claimed by the first refuses
    the second (sweep.folder.claim, the check every ``h2loop sweep`` makes before running anything); a scenario
    that reads no file keeps the fingerprint of the scenario's contents alone."""
    import hashlib

    from h2loop.core import H2loopError
    from h2loop.sweep.folder import claim
    from h2loop.sweep.spec import flatten

    route = tmp_path / "ride.csv"
    route.write_text("distance [m],elevation [m]\n0,0\n100,1\n200,1\n")
    scen = tmp_path / "ride.toml"
    scen.write_text('params = "hung2020_hybrid"\n[signals.grade]\nkind = "route"\nfile = "ride.csv"\n'
                    '[simulation]\nduration = 1.0\nsolver = "rk4"\nstep = 0.001\n')
    p = _sweep(tmp_path, '[vary."plant.stack.cells"]\nvalues = [20.0, 30.0]\n', scenario=scen)
    a = load_sweep(p)
    route.write_text("distance [m],elevation [m]\n0,0\n100,1\n200,1\n")
    assert load_sweep(p).fingerprint == a.fingerprint
    out = tmp_path / "o"
    with claim(out, a, _keys_of(p), 2):
        pass
    route.write_text("distance [m],elevation [m]\n0,0\n100,2\n200,1\n")
    b = load_sweep(p)
    assert b.fingerprint != a.fingerprint
    with pytest.raises(H2loopError, match="its scenario or the overrides changed"), claim(out, b, _keys_of(p), 2):
        pass
    plain = load_sweep(_sweep(tmp_path, KP, "plain.toml"))
    items = sorted((k, repr(v)) for k, v in flatten(plain.base_data))
    assert plain.base.files == () and plain.fingerprint == hashlib.sha256(repr(items).encode()).hexdigest()[:16]

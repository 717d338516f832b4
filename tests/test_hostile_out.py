"""Output folders as a hostile or unlucky user meets them: a bad ``--out`` is refused before anything is
simulated; a run folder is replaced as a whole (a full disk, an interrupt or a kill leaves the earlier set);
files get the user's umask; two identical runs write identical Parquet files.

Oracles: the CLI contract (exit 2, one line, nothing simulated: the simulation is replaced by a function that
fails the test if called); byte equality of files before and after; ``stat`` modes against ``0o666 & ~umask``.
"""

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import h2loop.run
from h2loop.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SCEN = ROOT / "scenarios" / "first_order_pi.toml"
FAST = ["--set", "simulation.duration=5.0"]


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())}


def _no_simulation(monkeypatch):
    def fail(*a, **k):
        raise AssertionError("simulated although --out is unusable")

    monkeypatch.setattr(h2loop.run, "run_spec", fail)
    monkeypatch.setattr("h2loop.sweep.run_sweep", fail)
    monkeypatch.setattr("h2loop.cli.reproduce.reproduce", fail)


def _bad_outs(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("mine\n")
    cases = [("", "--out is empty"), ("   ", "--out is empty"), (str(a_file), "is an existing file"),
             (str(a_file / "sub"), "is a file, so no folder can be made under it"),
             (str(a_file / "sub" / "deeper"), "is a file, so no folder can be made under it"),
             ("/dev/null", "not a folder (a device"), ("/proc/h2loop-out", "cannot write in '/proc'")]
    return [c for c in cases if not c[0].startswith(("/dev", "/proc")) or Path(c[0]).parent.exists()]


@pytest.mark.parametrize("cmd", ["run", "sweep", "reproduce", "demo"])
def test_bad_out_is_refused_before_simulating(cmd, tmp_path, capsys, monkeypatch):
    _no_simulation(monkeypatch)
    src = {"run": [str(SCEN)], "sweep": [str(ROOT / "sweeps" / "first_order_pi_gains.toml")],
           "reproduce": ["hung2020", "--quick"], "demo": ["--quick"]}[cmd]
    for out, hint in _bad_outs(tmp_path):
        assert main([cmd, *src, "--out", out]) == 2, out
        err = capsys.readouterr().err
        assert hint in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err, (out, err)
    assert (tmp_path / "a_file").read_text() == "mine\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through permission bits")
def test_a_read_only_folder_is_refused(tmp_path, capsys, monkeypatch):
    _no_simulation(monkeypatch)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        assert main(["run", str(SCEN), "--out", str(ro / "out")]) == 2
        assert "cannot write in" in capsys.readouterr().err
    finally:
        ro.chmod(0o755)


def test_a_folder_with_the_users_files_is_not_replaced(tmp_path, capsys, monkeypatch):
    _no_simulation(monkeypatch)
    out = tmp_path / "out"
    out.mkdir()
    (out / "thesis.tex").write_text("keep me")
    assert main(["run", str(SCEN), "--out", str(out)]) == 2
    assert "holds files that are not an h2loop run (thesis.tex)" in capsys.readouterr().err
    assert _snapshot(out) == {"thesis.tex": b"keep me"}


def test_the_current_folder_is_not_replaced(tmp_path, capsys, monkeypatch):
    _no_simulation(monkeypatch)
    monkeypatch.chdir(tmp_path)
    for out in (".", str(tmp_path), str(tmp_path.parent)):
        assert main(["run", str(SCEN), "--out", out]) == 2
        assert "is the current folder (or holds it)" in capsys.readouterr().err


def test_rerun_replaces_the_set_as_a_whole_and_a_failed_rerun_changes_nothing(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    assert main(["run", str(SCEN), "--out", str(out), *FAST]) == 0
    first = _snapshot(out)
    assert sorted(first) == ["overview.png", "summary.json", "trajectory.csv", "trajectory.parquet"]
    assert main(["run", str(SCEN), "--out", str(out), *FAST, "--set", "plant.gain=3.0"]) == 0
    second = _snapshot(out)
    assert all(second[k] != first[k] for k in ("trajectory.csv", "trajectory.parquet", "summary.json"))
    capsys.readouterr()
    # a full disk while the CSV is written, then an interrupt while the figure is drawn: the second set stays
    import h2loop.run.files as run_mod

    def full(*a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(run_mod, "write_csv", full)
    assert main(["run", str(SCEN), "--out", str(out), *FAST, "--set", "plant.gain=1.0"]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and "nothing was changed" in err and len(err.splitlines()) == 1
    monkeypatch.undo()
    monkeypatch.setattr("h2loop.plot.overview.overview_figure",
                        lambda *a, **k: (_ for _ in ()).throw(KeyboardInterrupt))
    assert main(["run", str(SCEN), "--out", str(out), *FAST, "--set", "plant.gain=1.0"]) == 130
    assert _snapshot(out) == second
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temporary left beside it


def test_a_kill_during_writing_leaves_the_old_set_and_its_temporaries_are_cleaned(tmp_path):
    out = tmp_path / "out"
    assert main(["run", str(SCEN), "--out", str(out), *FAST]) == 0
    before = _snapshot(out)
    code = ("import os, sys; from h2loop.cli.main import main; import h2loop.plot.overview as o; "
            "o.overview_figure = lambda *a, **k: os.kill(os.getpid(), 9); "
            f"main(['run', {str(SCEN)!r}, '--out', {str(out)!r}, '--set', 'simulation.duration=5.0', "
            "'--set', 'plant.gain=3.0'])")
    r = subprocess.run([sys.executable, "-c", code], env=os.environ | {"H2LOOP_CACHE_DIR": "off"})
    assert r.returncode == -9
    stale = [p for p in tmp_path.iterdir() if p.name != "out"]
    assert len(stale) == 1 and stale[0].name.startswith(".out.") and stale[0].name.endswith(".h2loop-tmp")
    assert _snapshot(out) == before
    (out / ".trajectory.csv.1-x-y.tmp").write_text("")  # another machine's temporary: not ours to remove
    assert main(["run", str(SCEN), "--out", str(out), *FAST]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert sorted(_snapshot(out)) == sorted(before)


def test_files_get_the_users_umask(tmp_path):
    old = os.umask(0o027)
    try:
        assert main(["run", str(SCEN), "--out", str(tmp_path / "out"), *FAST]) == 0
    finally:
        os.umask(old)
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "out").iterdir()}
    assert set(modes.values()) == {0o640}, modes
    assert (tmp_path / "out").stat().st_mode & 0o777 == 0o750


def test_two_identical_runs_write_identical_parquet(tmp_path):
    for name in ("a", "b"):
        assert main(["run", str(SCEN), "--out", str(tmp_path / name), *FAST]) == 0
    a, b = (tmp_path / n / "trajectory.parquet" for n in ("a", "b"))
    assert a.read_bytes() == b.read_bytes()
    assert (tmp_path / "a" / "trajectory.csv").read_bytes() == (tmp_path / "b" / "trajectory.csv").read_bytes()
    assert "wall time [s]" in json.loads((tmp_path / "a" / "summary.json").read_text())

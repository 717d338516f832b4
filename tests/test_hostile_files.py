"""Hostile input files: every file of the corpus in tests/hostile/ and every file that is not UTF-8 TOML is
answered with exit status 2, one line naming the key or the file's defect, no traceback, nothing written.

Oracle: the CLI contract (exit status 2, one ``h2loop: error:`` line, ``--out`` untouched) and each corpus
file's own ``# expect:`` line; the size limit is the documented :data:`h2loop.core.tomlfile.MAX_FILE_BYTES`.
"""

import os
import time
from pathlib import Path

import pytest

from h2loop.cli.main import main
from h2loop.core.errors import ScenarioError
from h2loop.core.parameters import ParameterSet
from h2loop.core.tomlfile import MAX_FILE_BYTES, read_toml

ROOT = Path(__file__).resolve().parents[1]
HOSTILE = Path(__file__).parent / "hostile"
SCEN = ROOT / "scenarios" / "first_order_pi.toml"
CORPUS = sorted((HOSTILE / "scenarios").glob("*.toml")) + sorted((HOSTILE / "sweeps").glob("*.toml"))


def _expect(path):
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: "), path
    return first.removeprefix("# expect: ")


def _refused(capsys, argv, hint, out):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, (argv, err)
    assert err.startswith("h2loop: error: ") and len(err.strip().splitlines()) == 1, err
    assert hint in err and "Traceback" not in err, (hint, err)
    assert not Path(out).exists()
    return err


@pytest.mark.parametrize("path", CORPUS, ids=[f"{p.parent.name}/{p.stem}" for p in CORPUS])
def test_corpus_file_is_refused_with_one_line(path, tmp_path, capsys):
    cmd = "run" if path.parent.name == "scenarios" else "sweep"
    out = tmp_path / "out"
    extra = ["--no-progress"] if cmd == "sweep" else []
    _refused(capsys, [cmd, str(path), "--out", str(out), *extra], _expect(path), out)


def _scenario_bytes():
    return SCEN.read_bytes().replace(b'description = "', 'description = "caf\u00e9 '.encode())


BAD_BYTES = {
    "latin1": (lambda: _scenario_bytes().decode().encode("latin-1"), "is not UTF-8 text (byte 0xe9 at line 4"),
    "utf16": (lambda: SCEN.read_text().encode("utf-16"), "is UTF-16 text: save it as UTF-8"),
    "utf32": (lambda: SCEN.read_text().encode("utf-32"), "is UTF-32 text"),
    "binary": (lambda: bytes(range(256)) * 8, "is a binary file"),
    "png": (lambda: b"\x89PNG\r\n\x1a\n" + bytes(64), "binary file"),
    "empty": (lambda: b"", "needs 'params"),
}


@pytest.mark.parametrize("kind", sorted(BAD_BYTES))
@pytest.mark.parametrize("cmd", ["run", "sweep"])
def test_files_that_are_not_utf8_toml(kind, cmd, tmp_path, capsys):
    make, hint = BAD_BYTES[kind]
    p = tmp_path / f"{kind}.toml"
    p.write_bytes(make())
    if cmd == "sweep" and kind == "empty":
        hint = "needs 'scenario'"
    _refused(capsys, [cmd, str(p), "--out", str(tmp_path / "o")], hint, tmp_path / "o")


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + SCEN.read_bytes())
    assert read_toml(p)[0]["params"] == "textbook_first_order"


@pytest.mark.parametrize("cmd", ["run", "sweep"])
def test_a_50_mb_file_is_refused_at_once_with_the_limit(cmd, tmp_path, capsys):
    p = tmp_path / "huge.toml"
    with open(p, "wb") as f:  # sparse: 50 MB long, costs no disk
        f.truncate(50 * 1024 * 1024)
    t0 = time.perf_counter()
    err = _refused(capsys, [cmd, str(p), "--out", str(tmp_path / "o")], "is too large (52428800 bytes)",
                   tmp_path / "o")
    assert "the limit is 4 MiB" in err and time.perf_counter() - t0 < 2.0


def test_a_file_that_grows_past_the_limit_is_read_no_further(tmp_path, monkeypatch):
    """Memory stays bounded: at most MAX_FILE_BYTES + 1 bytes are read, whatever the size the file reports."""
    p = tmp_path / "growing.toml"
    p.write_bytes(b"# " + b"x" * (MAX_FILE_BYTES + 10))
    real_stat = os.stat
    monkeypatch.setattr(os, "stat", lambda q, *a, **k: os.stat_result((*real_stat(q)[:6], 10, *real_stat(q)[7:]))
                        if str(q) == str(p) else real_stat(q, *a, **k))
    with pytest.raises(ScenarioError, match="too large"):
        read_toml(p)


@pytest.mark.parametrize("where,hint", [("/dev/zero", "not a regular file"), ("/dev/null", "not a regular file"),
                                        ("DIR", "is a directory"), ("MISSING", "No such file")])
@pytest.mark.parametrize("cmd", ["run", "sweep"])
def test_devices_folders_and_missing_files(where, hint, cmd, tmp_path, capsys):
    if where.startswith("/dev") and not Path(where).exists():
        pytest.skip(f"{where} does not exist here")
    path = {"DIR": str(tmp_path), "MISSING": str(tmp_path / "missing.toml")}.get(where, where)
    _refused(capsys, [cmd, path, "--out", str(tmp_path / "o")], hint, tmp_path / "o")


def test_a_fifo_is_refused_without_blocking(tmp_path, capsys):
    if not hasattr(os, "mkfifo"):
        pytest.skip("no named pipes here")
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    _refused(capsys, ["run", str(fifo), "--out", str(tmp_path / "o")], "not a regular file", tmp_path / "o")


def test_the_scenario_a_sweep_names_is_read_with_the_same_bounds(tmp_path, capsys):
    scen = tmp_path / "scen.toml"
    scen.write_bytes(SCEN.read_text().encode("utf-16"))
    sweep = tmp_path / "s.toml"
    sweep.write_text('scenario = "scen.toml"\n[vary."controller.kp"]\nvalues = [1.0]\n')
    _refused(capsys, ["sweep", str(sweep), "--out", str(tmp_path / "o")], "scen.toml' is UTF-16 text",
             tmp_path / "o")


@pytest.mark.parametrize("content,hint", [(b"\xff\xfe[\x00s\x00", "UTF-16"), (b"[set]\nname = \xe9\n", "UTF-8"),
                                          (b"x = " + b"[" * 2000 + b"]" * 2000, "nested deeper than 32")])
def test_parameter_set_files_alike(content, hint, tmp_path):
    p = tmp_path / "myset.toml"
    p.write_bytes(content)
    with pytest.raises(ScenarioError, match=hint):
        ParameterSet.from_toml(p)


def test_deep_overrides_are_refused(tmp_path, capsys):
    key = ".".join(["plant"] + ["a"] * 200)
    _refused(capsys, ["run", str(SCEN), "--out", str(tmp_path / "o"), "--set", f"{key}=1"],
             "nested deeper than 32", tmp_path / "o")

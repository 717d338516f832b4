"""Fit files are validated before anything runs: exit status 2, a message naming key, value and valid range,
and nothing written to --out. Oracle: the format of h2loop.fitting.spec and the parameter set's ranges."""

import pytest

from h2loop.cli.main import main

GOOD = {
    "head": 'scenario = "flat.toml"\ndata = "ride.csv"\n',
    "free": '[free."plant.bike.drag_area"]\nstart = 0.4\n',
    "match": '[match."speed [m/s]"]\nweight = 1.0\n',
}


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "flat.toml").write_text(open("scenarios/hung2020_flat.toml").read())
    (tmp_path / "ride.csv").write_text("time [s],speed [m/s]\n0.0,0.0\n1.0,1.0\n2.0,2.0\n")
    return tmp_path


def _write(folder, **parts):
    text = parts.get("top", "") + "".join(parts.get(k, v) for k, v in GOOD.items()) + parts.get("extra", "")
    (folder / "fit.toml").write_text(text)
    return folder / "fit.toml"


CASES = [
    ({"top": "typo = 1\n"}, ["typo", "top-level key"]),
    ({"free": '[free."plant.bike.drag_aera"]\nstart = 0.4\n'}, ["drag_aera", "plant.bike.drag_area"]),
    ({"free": '[free."plant.bike.drag_area"]\nstart = 7.0\n'}, ["free.plant.bike.drag_area.start", "7", "5"]),
    ({"free": '[free."plant.bike.drag_area"]\nstart = 0.4\nmin = 0.5\n'}, ["start", "0.4", "(0.5, 5)"]),
    ({"free": '[free."plant.bike.drag_area"]\nstrat = 0.4\n'}, ["strat", "start"]),
    ({"free": '[free."controller.speed_control"]\n'}, ["controller.speed_control", "real-valued"]),
    ({"free": ""}, ["free"]),
    ({"match": '[match."speed [m/s]"]\nweight = -1.0\n'}, ["match.speed [m/s].weight", "-1", "> 0"]),
    ({"match": '[match."sped [m/s]"]\n'}, ["sped [m/s]", "speed [m/s]"]),
    ({"head": 'scenario = "flat.toml"\ndata = "none.csv"\n'}, ["data", "none.csv"]),
    ({"head": 'scenario = "nope.toml"\ndata = "ride.csv"\n'}, ["scenario", "nope.toml"]),
    ({"head": 'scenario = "flat.toml"\n'}, ["[match]", "data"]),
    ({"match": ""}, ["data", "needs at least one [match"]),
    ({"extra": '[target.x]\ncolumn = "speed [m/s]"\nstatistic = "median"\nvalue = 1.0\n'},
     ["target.x.statistic", "median"]),
    ({"extra": '[target.x]\ncolumn = "sped [m/s]"\nvalue = 1.0\n'}, ["sped [m/s]", "speed [m/s]"]),
    ({"extra": "[options]\nstarts = 0\n"}, ["options.starts", "0", ">= 1"]),
    # how the residuals are differentiated (h2loop.fitting.gradient)
    ({"extra": '[options]\ngradient = "backward"\n'}, ["options.gradient", "backward", "forward", "reverse"]),
    ({"extra": '[options]\ngradient = "forward"\ncheckpoint = true\n'},
     ["options.checkpoint", "True", 'only with gradient = "reverse"']),
    ({"extra": '[options]\nadjoint = "adjoint"\n'}, ["options.adjoint", "adjoint", "recursive", "backsolve"]),
    ({"extra": '[options]\ngradient = "forward"\nadjoint = "backsolve"\n'},
     ["options.adjoint", "backsolve", 'only with gradient = "reverse"']),
    ({"extra": '[options]\nadjoint = "backsolve"\n'}, ["options.adjoint", "backsolve", "diffrax", "rk4"]),
    ({"extra": '[options]\ncheckpoint = "yes"\n'}, ["options.checkpoint", "yes"]),
    ({"extra": '[set]\n"simulation.duration" = 1.0\n'}, ["time [s]", "2", "[0, 1] s"]),
    # scalar targets over windows, relative to others, on several scenarios
    ({"extra": '[target.x]\ncolumn = "speed [m/s]"\nwindow = [1.0, 2.0]\nvalue = 1.0\n'},
     ["target.x.statistic", "final", "window"]),
    ({"extra": '[target.x]\ncolumn = "speed [m/s]"\nstatistic = "mean"\nwindow = [2.0, 1.0]\nvalue = 1.0\n'},
     ["target.x.window", "0 <= a < b"]),
    ({"extra": '[target.x]\ncolumn = "speed [m/s]"\nstatistic = "mean"\nwindow = [500.0, 600.0]\nvalue = 1.0\n'},
     ["target.x.window", "[500.0, 600.0]", "inside the logged run"]),
    ({"extra": '[target.x]\ncolumn = "speed [m/s]"\nscenario = "k30"\nvalue = 1.0\n'},
     ["target.x.scenario", "k30", "one of scenario"]),
    ({"extra": '[target.x]\ncolumn = "speed [m/s]"\nvalue = 1.0\nrelative_to = {column = "sped [m/s]"}\n'},
     ["target.x.relative_to.column", "sped [m/s]"]),
    ({"extra": '[scenarios.scenario]\nscenario = "flat.toml"\n'}, ["scenarios.scenario", "another label"]),
    ({"extra": '[scenarios.b]\nscenario = "flat.toml"\nset = {"plant.stack.cells" = -3.0}\n'},
     ["plant.stack.cells", "-3"]),
    ({"extra": '[scenarios.b]\nscenario = "gone.toml"\n'}, ["scenarios.b.scenario", "gone.toml"]),
    ({"head": 'data = "ride.csv"\n[scenarios.b]\nscenario = "flat.toml"\n'}, ["'data'", "scenario = "]),
    ({"head": "", "match": ""}, ["needs 'scenario", "[scenarios.LABEL]"]),
]


@pytest.mark.parametrize("parts, words", CASES, ids=[w[0] for _, w in CASES])
def test_bad_fit_file_exits_2_and_writes_nothing(folder, capsys, parts, words):
    path = _write(folder, **parts)
    out = folder / "out"
    assert main(["fit", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("h2loop: error:") and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


def test_scenarios_set_the_free_key_exits_2(folder, capsys):
    """A number both fixed by one scenario and freed by the fit is refused (which value would hold?)."""
    path = _write(folder, extra='[scenarios.b]\nscenario = "flat.toml"\nset = {"plant.bike.drag_area" = 0.6}\n'
                                '[scenarios.c]\nscenario = "flat.toml"\nset = {"plant.bike.drag_area" = 0.7}\n')
    assert main(["fit", str(path), "--out", str(folder / "out")]) == 2
    err = capsys.readouterr().err
    assert "scenario 'b' sets plant.bike.drag_area" in err and "Traceback" not in err
    assert not (folder / "out").exists()


def test_bad_data_column_exits_2(folder, capsys):
    (folder / "ride.csv").write_text("time [s],speed [m/s]\n0.0,0.0\n1.0,abc\n")
    assert main(["fit", str(_write(folder)), "--out", str(folder / "out")]) == 2
    assert "not numeric" in capsys.readouterr().err
    assert not (folder / "out").exists()


def test_scenario_names_a_missing_parameter_file(tmp_path, capsys):
    (tmp_path / "s.toml").write_text('params = "mine.toml"\n[simulation]\nduration = 1.0\n')
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out")]) == 2
    assert "mine.toml" in capsys.readouterr().err

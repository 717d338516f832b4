"""A user's route in a scenario (io.route_signal) and ``h2loop route import`` (cli.route): hybrid.md §6.1–6.3."""

import math
import re
from pathlib import Path

import gpxpy.gpx
import numpy as np
import pytest

from h2loop.cli.main import main
from h2loop.core import ParameterError, ScenarioError
from h2loop.io import load_scenario
from h2loop.io.route_file import read_route, reference_route
from h2loop.run import prepare, run_spec

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
BUILTIN = (SCENARIOS / "hybrid_bicycle.toml").read_text()
R1 = reference_route("hung2020_staircase")


def _scenario(folder: Path, grade_section: str, name="user.toml") -> Path:
    """The shipped hybrid scenario without ``controller.route``, with ``grade_section`` appended."""
    text = "\n".join(line for line in BUILTIN.splitlines() if not line.startswith("route = "))
    path = folder / name
    path.write_text(text + "\n\n[signals.grade]\n" + grade_section)
    return path


def _numbers(a) -> str:
    return "[" + ", ".join(repr(float(v)) for v in a) + "]"


@pytest.fixture(scope="module")
def builtin_run():
    return run_spec(load_scenario(SCENARIOS / "hybrid_bicycle.toml"))


def _assert_same_run(a, b):
    assert set(a[1].columns) == set(b[1].columns)
    for k in b[1].columns:
        np.testing.assert_array_equal(a[1][k], b[1][k], err_msg=k)
    ma, mb = a[2]["metrics"], b[2]["metrics"]
    assert ma.keys() == mb.keys()
    for k in mb:  # equal, or both NaN (a metric undefined on this run)
        assert ma[k] == mb[k] or (isinstance(mb[k], float) and math.isnan(ma[k]) and math.isnan(mb[k])), k


def test_user_route_file_equal_to_r1_rides_bit_for_bit_the_same(tmp_path, builtin_run):
    """Oracle: the built-in run on R1 (hybrid.md §6.4). A route file with R1's rows, named relative to the
    scenario file, replaces controller.route and gives the identical trajectory and summary, bit for bit."""
    (tmp_path / "routes").mkdir()
    (tmp_path / "routes" / "r1.csv").write_text("# R1 by hand\ndistance [m],elevation [m]\n0,0\n320,0\n730,6.97\n"
                                                "1140,17.63\n")
    spec = load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "routes/r1.csv"\n'))
    assert spec.params["controller.route"] == "hung2020_staircase"  # the default, not what is ridden
    run = run_spec(spec)
    assert run[2]["metrics"]["finished"] and run[2]["metrics"]["final distance [m]"] >= 1140.0
    _assert_same_run(run, builtin_run)


def test_distance_steps_equal_to_r1_grades_ride_the_same(tmp_path, builtin_run):
    """Oracle: the built-in run; distance_steps with R1's distances and its grades Δz/Δx (as doubles) is the same
    route, so the same run bit for bit."""
    section = f'kind = "distance_steps"\ndistances = {_numbers(R1.distance)}\nvalues = {_numbers(R1.grade)}\n'
    _assert_same_run(run_spec(load_scenario(_scenario(tmp_path, section))), builtin_run)


def test_route_file_grade_by_distance_of_known_segments(tmp_path):
    """Oracle: hybrid.md §6.1/§6.2 by hand: segments (0, 0)-(50, 0)-(150, 3)-(250, 1)-(400, 1) have grades
    0, 0.03, -0.02, 0; at every logged sample the grade is that of the segment holding x_n (from the held
    distance measured at the tick), 0 past L = 400 m; the speed reference column holds by row."""
    (tmp_path / "hilly.csv").write_text("distance [m],elevation [m],wind [m/s],speed reference [m/s]\n"
                                        "0,0,0,8\n50,0,0,8\n150,3,0,9\n250,1,0,7\n400,1,0,7\n")
    run = run_spec(load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "hilly.csv"\n'),
                                 {"simulation.duration": 65.0}))
    tr = run[1]
    x, g, v = tr["distance [m]"], tr["grade [-]"], tr["speed reference [m/s]"]
    rows = np.array([0.0, 50.0, 150.0, 250.0, 400.0])
    seg = np.array([sum(xn >= r - 1e-9 * max(1.0, r) for r in rows[1:]) for xn in x])
    expected = np.array([0.0, 3.0 / 100.0, -2.0 / 100.0, 0.0, 0.0])[seg]
    np.testing.assert_array_equal(g, expected)
    np.testing.assert_array_equal(v, np.array([8.0, 8.0, 9.0, 7.0, 7.0])[seg])
    assert x[-1] > 400.0 and {0, 1, 2, 3, 4} <= set(seg.tolist())  # every segment was ridden


@pytest.mark.parametrize(("section", "message"), [
    ('kind = "distance_steps"\ndistances = [0.0, 10.0]\nvalues = [0.0, 0.01]\n', "1 values, one per segment"),
    ('kind = "distance_steps"\ndistances = [5.0, 10.0]\nvalues = [0.01]\n', "starting at 0 and strictly"),
    ('kind = "distance_steps"\ndistances = [0.0, 20.0, 10.0]\nvalues = [0.0, 0.01]\n', "strictly increasing"),
    ('kind = "distance_steps"\ndistances = [0.0, 10.0]\nvalues = [nan]\n', "values\\[0\\] = nan"),
    ('kind = "distance_steps"\ndistances = [0.0, 10.0]\n', "needs 'values'"),
    ('kind = "distance_steps"\ndistances = [0.0, 10.0]\nvalues = ["a"]\n', "values\\[0\\] = 'a' is not a number"),
    ('kind = "route"\n', "needs 'file'"),
    ('kind = "route"\nfile = "missing.csv"\n', "cannot read route file"),
    ('kind = "route"\nfile = "r.csv"\ntimes = [0.0]\n', "does not take \\['times'\\]"),
    ('kind = "route"\nfile = "bad.csv"\n', "strictly increase"),
])
def test_bad_user_routes_are_refused(tmp_path, section, message):
    """Oracle: the boundary contract (§6.2 rules; the key, the value and the valid range)."""
    (tmp_path / "r.csv").write_text("distance [m],elevation [m]\n0,0\n10,1\n")
    (tmp_path / "bad.csv").write_text("distance [m],elevation [m]\n0,0\n10,1\n10,2\n")
    with pytest.raises((ScenarioError, ParameterError), match=message):
        load_scenario(_scenario(tmp_path, section))


def test_route_signals_need_a_system_with_a_route(tmp_path):
    """Oracle: the contract: only the hybrid bicycle rides a route; only ``grade`` is given by distance."""
    (tmp_path / "r.csv").write_text("distance [m],elevation [m]\n0,0\n10,1\n")
    p = tmp_path / "ebike.toml"
    p.write_text('params = "hung2020"\n[signals.grade]\nkind = "route"\nfile = "r.csv"\n'
                 "[simulation]\nduration = 1.0\n")
    with pytest.raises(ScenarioError, match="system 'bicycle'"):
        run_spec(load_scenario(p))
    p.write_text(BUILTIN + '\n[signals."speed reference"]\nkind = "route"\nfile = "r.csv"\n')
    with pytest.raises(ScenarioError, match="is for signals grade"):
        load_scenario(p)
    p.write_text(BUILTIN + '\n[signals.grade]\nkind = "steps"\ntimes = [0.0, 40.0]\nvalues = [0.0, 0.02]\n')
    with pytest.raises(ScenarioError, match="written by its controllers.*kind = \"route\""):
        run_spec(load_scenario(p))  # would be overwritten by the route: refused, not ignored


def test_distance_steps_laps_need_a_closed_route(tmp_path):
    """Oracle: laps repeat the segments (net climb Σ G Δx must be 0, §6.4 R2); an open route is refused."""
    from h2loop.io.route_signal import route_signal

    closed = route_signal("grade", {"kind": "distance_steps", "distances": [0.0, 100.0, 200.0],
                                    "values": [0.01, -0.01]}, None)
    x, g, _, _ = closed.arrays(3)
    np.testing.assert_array_equal(x, [0.0, 100.0, 200.0, 300.0, 400.0, 500.0, 600.0])
    np.testing.assert_array_equal(g, [0.01, -0.01] * 3)
    open_ = route_signal("grade", {"kind": "distance_steps", "distances": [0.0, 100.0], "values": [0.01]}, None)
    with pytest.raises(ScenarioError, match="needs a closed route"):
        open_.arrays(2)


def _gpx(path, points):
    doc = gpxpy.gpx.GPX()
    trk, seg = gpxpy.gpx.GPXTrack(), gpxpy.gpx.GPXTrackSegment()
    seg.points = [gpxpy.gpx.GPXTrackPoint(a, b, elevation=e) for a, b, e in points]
    trk.segments.append(seg)
    doc.tracks.append(trk)
    path.write_text(doc.to_xml())
    return path


def test_route_import_command_haversine_and_smoothing(tmp_path, capsys):
    """Oracle: closed forms. Points along the parallel φ = 50° every Δλ = 1e-4° are d = 2R asin(cos φ sin(Δλ/2))
    apart (haversine, R = 6 371 008.8 m); the elevation rises 0.5 m per point. The file holds x_k = 10 k up to
    ⌊s_end/10⌋, the linear interpolation of the points, averaged over 11 points with the ends padded (§6.3,
    computed here by an explicit loop)."""
    phi, dlam, n = 50.0, 1e-4, 40
    d = 2 * 6371008.8 * math.asin(math.cos(math.radians(phi)) * math.sin(math.radians(dlam) / 2))
    pts = [(phi, 7.0 + i * dlam, 100.0 + 0.5 * i) for i in range(n)]
    pts.insert(5, (phi, 7.0 + 4 * dlam + 1e-9, 999.0))  # 0.07 mm after point 4: dropped (< 0.5 m)
    gpx = _gpx(tmp_path / "ride.gpx", pts)
    assert main(["route", "import", str(gpx), "--out", str(tmp_path / "ride.csv")]) == 0
    route = read_route(tmp_path / "ride.csv")
    s = d * np.arange(n)
    x = 10.0 * np.arange(math.floor(s[-1] / 10.0) + 1)
    np.testing.assert_allclose(route.distance, x, rtol=0, atol=0)
    z = 100.0 + 0.5 * x / d
    padded = [z[0]] * 5 + list(z) + [z[-1]] * 5
    smooth = np.array([sum(padded[k:k + 11]) / 11.0 for k in range(x.size)])
    np.testing.assert_allclose(route.elevation, smooth, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(route.wind, 0.0)
    np.testing.assert_allclose(route.grade[10:-10], 0.5 / d, rtol=1e-9)  # interior: the track's own slope


@pytest.mark.parametrize(("kind", "message"), [
    ("no_ele", "has no <ele>"), ("not_xml", "cannot read GPX file"), ("lat", "latitude in \\[-90, 90\\]"),
    ("short", "at least 10 m"), ("txt", "ending in .csv"), ("missing", "cannot read GPX file"),
])
def test_route_import_refuses_bad_files_in_one_line(tmp_path, capsys, kind, message):
    """Oracle: the CLI contract: exit 2, one line ``h2loop: error: ...`` naming the problem, nothing written."""
    good = [(45.0, 7.0 + i * 1e-4, 10.0) for i in range(20)]
    path = tmp_path / "t.gpx"
    if kind == "no_ele":
        _gpx(path, good[:3] + [(45.0, 7.01, None)])
    elif kind == "not_xml":
        path.write_text("<gpx version='1.1'><trk>")
    elif kind == "lat":
        _gpx(path, [(91.0, 7.0, 1.0)] + good)
    elif kind == "short":
        _gpx(path, good[:2])
    elif kind != "missing":
        _gpx(path, good)
    out = tmp_path / ("route.txt" if kind == "txt" else "route.csv")
    assert main(["route", "import", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("h2loop: error: ") and re.search(message, err[0])
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == (["t.gpx"] if kind != "missing" else [])


def test_sweep_rides_the_scenarios_route_file(tmp_path):
    """Oracle: the System contract, a sweep's design equals the run of that design alone; the route file is found
    relative to the scenario (not the working directory), and the route's length L = 20 m sets the finish."""
    from h2loop.sweep import load_sweep, run_sweep
    from h2loop.sweep.dataset import load_results

    (tmp_path / "scen").mkdir()
    (tmp_path / "scen" / "ramp.csv").write_text("distance [m],elevation [m]\n0,0\n10,0\n20,0.4\n")
    scen = tmp_path / "scen" / "s.toml"
    scen.write_text('params = "hung2020_hybrid"\n[signals.grade]\nkind = "route"\nfile = "ramp.csv"\n'
                    '[simulation]\nduration = 10.0\nsolver = "rk4"\nstep = 0.001\n')
    sweep = tmp_path / "w.toml"
    sweep.write_text('scenario = "scen/s.toml"\nchunk_size = 2\n[vary."plant.stack.cells"]\nvalues = [20.0, 40.0]\n')
    run_sweep(load_sweep(sweep), tmp_path / "out", progress=False)
    df = load_results(tmp_path / "out").frame
    assert len(df) == 2 and (df["status"] == "ok").all()
    for _, row in df.iterrows():
        _, tr, summary = run_spec(load_scenario(scen, {"plant.stack.cells": row["plant.stack.cells"]}))
        assert summary["metrics"]["finished"] and tr["distance [m]"][-1] > 20.0
        for name in ("finish time [s]", "hydrogen [g/km]", "energy balance residual [-]"):
            assert row[f"metric:{name}"] == pytest.approx(float(summary["metrics"][name]), rel=1e-12, abs=1e-15)


def test_run_command_refuses_a_bad_route_in_one_line(tmp_path, capsys):
    """Oracle: the CLI contract: ``h2loop run`` on a scenario with a bad route exits 2 with one line and writes
    nothing; a route file saved with a UTF-8 byte-order mark (spreadsheets) reads as plain UTF-8."""
    (tmp_path / "bom.csv").write_bytes("\ufeffdistance [m],elevation [m]\n0,0\n10,1\n".encode())
    np.testing.assert_array_equal(read_route(tmp_path / "bom.csv").grade, [0.1])
    scen = _scenario(tmp_path, 'kind = "distance_steps"\ndistances = [0.0, 10.0]\nvalues = [0.0, 0.01]\n')
    assert main(["run", str(scen), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "signals.grade.values" in err[0] and "1 values, one per segment" in err[0]
    assert not (tmp_path / "out").exists()


def test_speed_reference_by_distance_steps_merges_into_the_route(tmp_path):
    """Oracle: the same route written out by hand. Speed steps 8 m/s on [0, 100), 9 m/s from 100 m (rows
    0, 100, 200) on the built-in R1 ride bit for bit as a route file with rows 0, 100, 200, 320, 730, 1140, R1's
    elevations and a speed column 8, 9, 9, 9, 9, 9 (merged rows keep R1's grades; the last value past its rows)."""
    speed = ('[signals."speed reference"]\nkind = "distance_steps"\ndistances = [0.0, 100.0, 200.0]\n'
             "values = [8.0, 9.0]\n")
    steps = tmp_path / "steps.toml"
    steps.write_text(BUILTIN + "\n" + speed)
    (tmp_path / "merged.csv").write_text("distance [m],elevation [m],speed reference [m/s]\n0,0,8\n100,0,9\n"
                                         "200,0,9\n320,0,9\n730,6.97,9\n1140,17.63,9\n")
    a = run_spec(load_scenario(steps, {"simulation.duration": 35.0}))
    b = run_spec(load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "merged.csv"\n'),
                               {"simulation.duration": 35.0}))
    _assert_same_run(a, b)
    x, v = a[1]["distance [m]"], a[1]["speed reference [m/s]"]
    np.testing.assert_array_equal(v, np.where(x >= 100.0 - 1e-7, 9.0, 8.0))
    assert x[-1] > 200.0
    with pytest.raises(ScenarioError, match="already gives a speed reference"):
        run_spec(load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "merged.csv"\n' + speed,
                                         name="both.toml")))


def test_route_wind_equals_the_constant_wind_parameter(tmp_path, builtin_run):
    """Oracle: hybrid.md §6.1, drag on v + (v_w + w(x)). R1 with a wind column of 2 m/s on every row rides bit
    for bit as R1 with plant.air.wind_speed = 2 (v + (0 + 2) = v + (2 + 0)); the wind column is the route's."""
    (tmp_path / "windy.csv").write_text("distance [m],elevation [m],wind [m/s]\n0,0,2\n320,0,2\n730,6.97,2\n"
                                        "1140,17.63,2\n")
    a = run_spec(load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "windy.csv"\n'),
                               {"simulation.duration": 30.0}))
    b = run_spec(load_scenario(SCENARIOS / "hybrid_bicycle.toml", {"simulation.duration": 30.0,
                                                                   "plant.air.wind_speed": 2.0}))
    np.testing.assert_array_equal(a[1]["wind speed [m/s]"], 2.0)
    np.testing.assert_array_equal(b[1]["wind speed [m/s]"], 0.0)
    for k in b[1].columns:
        if k != "wind speed [m/s]":
            np.testing.assert_array_equal(a[1][k], b[1][k], err_msg=k)
    assert not np.array_equal(a[1]["speed [m/s]"], builtin_run[1]["speed [m/s]"][: a[1]["speed [m/s]"].size])


def test_route_wind_by_distance_in_the_drag(tmp_path):
    """Oracle: eq. (3) by hand, F_w = ½ ρ C_dA (v + v_w + w_i)|v + v_w + w_i| with w_i the wind of the row
    holding x_n: rows 0 / 40 / 80 m with wind 0 / 3 / -2 m/s (and -2 past L = 120 m)."""
    from h2loop import params

    ps = params.load("hung2020_hybrid")
    (tmp_path / "w.csv").write_text("distance [m],elevation [m],wind [m/s]\n0,0,0\n40,0,3\n80,0,-2\n120,0,-2\n")
    tr = run_spec(load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "w.csv"\n'),
                                {"simulation.duration": 25.0}))[1]
    x, v, w = tr["distance [m]"], tr["speed [m/s]"], tr["wind speed [m/s]"]
    seg = np.array([sum(xn >= r - 1e-9 * max(1.0, r) for r in (40.0, 80.0, 120.0)) for xn in x])
    np.testing.assert_array_equal(w, np.array([0.0, 3.0, -2.0, -2.0])[seg])
    rel = v + (ps["plant.air.wind_speed"] + w)
    f_w = 0.5 * ps["plant.air.density"] * ps["plant.bike.drag_area"] * rel * np.abs(rel)
    np.testing.assert_allclose(tr["wind force [N]"], f_w, rtol=1e-12, atol=1e-12)
    assert {0, 1, 2, 3} <= set(seg.tolist())


WIND = ('[signals."wind speed"]\nkind = "distance_steps"\ndistances = [0.0, 100.0, 500.0]\n'
        "values = [1.5, -2.0]\n")


def test_wind_by_distance_steps_merges_into_the_route(tmp_path):
    """Oracle: the same route written out by hand. Head wind 1.5 m/s on [0, 100), -2 m/s from 100 m (rows 0, 100,
    500) on the built-in R1 rides bit for bit as a route file with rows 0, 100, 320, 500, 730, 1140, R1's
    elevations and a wind column 1.5, -2, -2, -2, -2, -2 (merged rows keep R1's grades; the last value past its
    rows, hybrid.md §6.1); a route file's own wind column and a wind signal together are refused."""
    steps = tmp_path / "steps.toml"
    steps.write_text(BUILTIN + "\n" + WIND)
    (tmp_path / "merged.csv").write_text("distance [m],elevation [m],wind [m/s]\n0,0,1.5\n100,0,-2\n320,0,-2\n"
                                         "500,3.06,-2\n730,6.97,-2\n1140,17.63,-2\n")
    a = run_spec(load_scenario(steps, {"simulation.duration": 30.0}))
    b = run_spec(load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "merged.csv"\n'),
                               {"simulation.duration": 30.0}))
    x, w = a[1]["distance [m]"], a[1]["wind speed [m/s]"]
    np.testing.assert_array_equal(w, np.where(x >= 100.0 - 1e-7, -2.0, 1.5))
    assert x[-1] > 100.0
    for k in ("distance [m]", "speed [m/s]", "wind speed [m/s]", "grade [-]", "battery SOC [-]"):
        np.testing.assert_allclose(a[1][k], b[1][k], rtol=1e-12, atol=1e-12, err_msg=k)
    with pytest.raises(ScenarioError, match="already gives a wind"):
        (tmp_path / "w.csv").write_text("distance [m],elevation [m],wind [m/s]\n0,0,0\n40,0,3\n")
        run_spec(load_scenario(_scenario(tmp_path, 'kind = "route"\nfile = "w.csv"\n' + WIND, name="both.toml")))


def test_wind_by_distance_equals_time_steps_at_constant_speed(tmp_path):
    """Oracle: at constant speed v the distance-indexed wind w(x) equals the time steps with switch times x_i / v
    (hybrid.md §6.1: the time rule of core/signal.py applied to distance). The route schedule is the one the
    scenario builds (parsed, merged into R1's rows), driven by a plant whose distance is v t."""
    from h2loop import sim
    from h2loop.core import Scenario, SolverOptions
    from h2loop.core.signal import Constant, Steps
    from h2loop.models import LinearPlant

    steps = tmp_path / "steps.toml"
    steps.write_text(BUILTIN + "\n" + WIND)
    route = prepare(load_scenario(steps))[0].controllers[0]
    assert route.length == R1.length
    v = 4.0
    plant = LinearPlant([[0.0]], [[1.0]], states=[("distance", "m")], inputs=[("speed", "m/s")])
    time_wind = Steps([0.0, 100.0 / v], [1.5, -2.0])
    scen = Scenario(400.0, {"speed": Constant(v)}, solver=SolverOptions("rk4", 0.5))
    tr = sim.simulate(plant, type(route)(route.params["distances"], route.params["grade"][:-1], sample_time=0.5,
                                         wind=route.params["wind_speed"]), scen)
    expected = np.array([float(time_wind(t)) for t in tr["time [s]"]])
    np.testing.assert_array_equal(tr["wind speed [m/s]"], expected)
    assert set(tr["wind speed [m/s]"].tolist()) == {1.5, -2.0} and tr["time [s]"][-1] * v > R1.length

"""Route files, GPX import and table signals (io.route_file, io.gpx_route, io.table_signal)."""

import gpxpy.gpx
import numpy as np
import pandas as pd
import pytest

from h2loop.core import ScenarioError
from h2loop.core.signal import PiecewiseLinear, Steps
from h2loop.io import load_scenario
from h2loop.io.gpx_route import EARTH_RADIUS, gpx_route, haversine, smooth
from h2loop.io.route_file import Route, read_route, write_route


def _write_gpx(path, lats, lons, eles, as_route=False):
    doc = gpxpy.gpx.GPX()
    if as_route:
        rte = gpxpy.gpx.GPXRoute()
        rte.points = [gpxpy.gpx.GPXRoutePoint(a, b, elevation=e) for a, b, e in zip(lats, lons, eles, strict=True)]
        doc.routes.append(rte)
    else:
        trk, seg = gpxpy.gpx.GPXTrack(), gpxpy.gpx.GPXTrackSegment()
        seg.points = [gpxpy.gpx.GPXTrackPoint(a, b, elevation=e) for a, b, e in zip(lats, lons, eles, strict=True)]
        trk.segments.append(seg)
        doc.tracks.append(trk)
    path.write_text(doc.to_xml())
    return path


@pytest.mark.parametrize("as_route", [False, True])
def test_gpx_round_trip_constant_grade(tmp_path, as_route):
    """Oracle: a track along a meridian, 2 % up, sampled every ~7 m: the haversine distance along a meridian is
    R Δφ exactly, so the resampled elevation on x_k = 10 k is 0.02 x_k; a moving average of a linear profile is
    the profile itself away from the padded ends (55 m), so the interior grade is 0.02."""
    dphi = np.degrees(7.0 / EARTH_RADIUS)
    lat = 45.0 + dphi * np.arange(300)
    s = EARTH_RADIUS * np.radians(lat - lat[0])
    path = _write_gpx(tmp_path / "ride.gpx", lat, np.full(lat.size, 7.0), 100.0 + 0.02 * s, as_route)
    route = gpx_route(path)
    assert route.distance[-1] == 10.0 * np.floor(s[-1] / 10.0)
    interior = (route.distance >= 60.0) & (route.distance <= route.length - 60.0)
    np.testing.assert_allclose(route.elevation[interior], 100.0 + 0.02 * route.distance[interior], atol=1e-6)
    np.testing.assert_allclose(route.grade[interior[:-1] & interior[1:]], 0.02, atol=1e-7)
    # and through a route file: the same numbers back
    back = read_route(write_route(tmp_path / "ride.csv", route, "from ride.gpx"))
    np.testing.assert_array_equal(back.distance, route.distance)
    np.testing.assert_array_equal(back.elevation, route.elevation)
    np.testing.assert_array_equal(back.wind, np.zeros_like(route.distance))


def test_gpx_drops_close_points_and_needs_elevation(tmp_path):
    """Oracle: hybrid.md §6.3 rules: points < 0.5 m from the last kept one are dropped; <ele> is required."""
    dphi = np.degrees(0.3 / EARTH_RADIUS)
    lat = np.array([0.0, dphi, 2 * dphi, 40 * dphi, 80 * dphi])  # 0.3 m, 0.6 m, 12 m, 24 m
    route = gpx_route(_write_gpx(tmp_path / "a.gpx", lat, np.zeros(5), [0.0, 50.0, 1.0, 2.0, 3.0]))
    # the 0.3 m point (elevation 50) is dropped: a kept spike would lift the resampled profile near 0
    assert np.max(route.elevation) < 3.0
    assert haversine(0.0, 0.0, 80 * dphi, 0.0) == pytest.approx(24.0, rel=1e-9)
    with pytest.raises(ScenarioError, match="has no <ele>"):
        gpx_route(_write_gpx(tmp_path / "b.gpx", lat, np.zeros(5), [0.0, None, 1.0, 2.0, 3.0]))


def test_moving_average_pads_the_ends():
    """Oracle: hand computation of an 11-point average with padding: a step 0 → 11 at the middle of 21 points."""
    v = np.r_[np.zeros(10), np.full(11, 11.0)]
    out = smooth(v)
    assert out[0] == 0.0 and out[-1] == 11.0 and out[10] == pytest.approx(6.0)


def test_route_file_errors_name_file_line_and_label(tmp_path):
    """Oracle: the boundary contract (the file, the line, the label)."""
    p = tmp_path / "r.csv"
    p.write_text("# c\ndistance [m],height [m]\n0,0\n")
    with pytest.raises(ScenarioError, match="unknown \\['height \\[m\\]'\\]"):
        read_route(p)
    p.write_text("distance [m],elevation [m]\n0,0\n10,x\n")
    with pytest.raises(ScenarioError, match="line 3: elevation \\[m\\] = 'x'"):
        read_route(p)
    p.write_text("distance [m],elevation [m]\n0,0\n10,1\n5,2\n")
    with pytest.raises(ScenarioError, match="strictly increase"):
        read_route(p)
    assert Route(np.array([0.0, 10.0]), np.array([0.0, 1.0])).grade[0] == pytest.approx(0.1)


def _scenario(tmp_path, body):
    p = tmp_path / "s.toml"
    p.write_text('params = "textbook_first_order"\n[simulation]\nduration = 10.0\n' + body)
    return p


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_table_signal_linear_and_hold(tmp_path, fmt):
    """Oracle: linear interpolation and zero-order hold by hand between the rows (1, 2) → (3, 6)."""
    (tmp_path / "data").mkdir()
    df = pd.DataFrame({"time [s]": [0.0, 1.0, 3.0], "setpoint [-]": [0.0, 2.0, 6.0]})
    f = tmp_path / "data" / f"ref.{fmt}"
    df.to_csv(f, index=False) if fmt == "csv" else df.to_parquet(f)
    for interp, cls, want in (("linear", PiecewiseLinear, 4.0), ("hold", Steps, 2.0)):
        spec = load_scenario(_scenario(tmp_path, f'[signals.setpoint]\nkind = "table"\nfile = "data/ref.{fmt}"\n'
                                       f'column = "setpoint [-]"\ninterpolation = "{interp}"\n'))
        sig = spec.signals["setpoint"]
        assert isinstance(sig, cls) and float(sig(2.0)) == pytest.approx(want)


def test_table_signal_errors(tmp_path):
    """Oracle: the boundary contract: missing column, wrong unit, non-increasing time, missing file."""
    pd.DataFrame({"time [s]": [0.0, 1.0, 1.0], "v [m/s]": [1.0, 2.0, 3.0]}).to_csv(tmp_path / "t.csv", index=False)
    cases = (('column = "w [m/s]"', "no column 'w \\[m/s\\]'"), ('column = "v [m/s]"\nunit = "-"', "is in \\[m/s\\]"),
             ('column = "v [m/s]"', "strictly increasing"), ('column = "v"', "needs its unit"))
    for extra, msg in cases:
        with pytest.raises(ScenarioError, match=msg):
            load_scenario(_scenario(tmp_path, f'[signals.u]\nkind = "table"\nfile = "t.csv"\n{extra}\n'))
    with pytest.raises(ScenarioError, match="cannot read table file"):
        load_scenario(_scenario(tmp_path, '[signals.u]\nkind = "table"\nfile = "none.csv"\ncolumn = "v [m/s]"\n'))

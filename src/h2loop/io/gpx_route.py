"""GPX import: a GPS track (GPX 1.1, TopoGrafix) as a route file with smoothed elevation (hybrid.md §6.3).

Parsed with gpxpy (Apache-2.0): the track points ``trk/trkseg/trkpt`` in document order (segments
concatenated), or the route points ``rte/rtept`` when there is no track; every point needs ``ele`` [m].
Horizontal distance by the haversine formula on the mean Earth radius R = 6 371 008.8 m; a point closer than
0.5 m to the last kept one is dropped. The elevation is resampled linearly onto ``x_k = 10 k`` m
(``k = 0..⌊s_end/10⌋``) and smoothed by a centred 11-point moving average (110 m, ends padded with the end
values); the route's grade is then the first difference of the smoothed elevation over 10 m; wind 0.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..core.errors import ScenarioError
from .route_file import Route

__all__ = ["gpx_points", "gpx_route", "haversine", "EARTH_RADIUS", "SPACING", "WINDOW", "MIN_STEP"]

EARTH_RADIUS = 6371008.8
"""Mean Earth radius [m] (IUGG)."""
SPACING, WINDOW, MIN_STEP = 10.0, 11, 0.5
"""Resampling step [m], moving-average points, and the shortest kept step [m]."""


def haversine(lat1, lon1, lat2, lon2):
    """Great-circle distance [m] between points given in degrees (arrays allowed)."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dphi, dlam = p2 - p1, np.radians(np.asarray(lon2) - np.asarray(lon1))
    a = np.sin(dphi / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dlam / 2) ** 2
    return 2 * EARTH_RADIUS * np.arcsin(np.sqrt(np.minimum(a, 1.0)))


def gpx_points(path) -> np.ndarray:
    """``(n, 3)`` latitude [°], longitude [°], elevation [m] of the track (or route) points in order."""
    import gpxpy
    import gpxpy.gpx

    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            doc = gpxpy.parse(fh)
    except (OSError, UnicodeDecodeError, gpxpy.gpx.GPXException) as e:
        raise ScenarioError(f"cannot read GPX file {path}: {e}") from None
    pts = [p for trk in doc.tracks for seg in trk.segments for p in seg.points]
    if not pts:
        pts = [p for rte in doc.routes for p in rte.points]
    if len(pts) < 2:
        raise ScenarioError(f"GPX file {path.name}: needs at least 2 track (trk/trkseg/trkpt) or route points")
    for i, p in enumerate(pts):
        if p.elevation is None or not math.isfinite(p.elevation):
            raise ScenarioError(f"GPX file {path.name}: point {i} ({p.latitude}, {p.longitude}) has no <ele>")
        if not (-90.0 <= p.latitude <= 90.0 and -180.0 <= p.longitude <= 180.0):
            raise ScenarioError(f"GPX file {path.name}: point {i} has lat = {p.latitude!r}, lon = {p.longitude!r}: "
                                "valid is latitude in [-90, 90] and longitude in [-180, 180] degrees (WGS 84)")
    return np.asarray([(p.latitude, p.longitude, p.elevation) for p in pts], dtype=float)


def _path_distance(pts):
    """Cumulative distance [m] of the kept points and their elevations (steps < 0.5 m dropped)."""
    keep, s = [0], [0.0]
    for i in range(1, len(pts)):
        d = float(haversine(pts[keep[-1], 0], pts[keep[-1], 1], pts[i, 0], pts[i, 1]))
        if d >= MIN_STEP:
            keep.append(i)
            s.append(s[-1] + d)
    return np.asarray(s), pts[keep, 2]


def smooth(values, window: int = WINDOW) -> np.ndarray:
    """Centred moving average over ``window`` points, ends padded with the end values."""
    h = window // 2
    padded = np.concatenate([np.full(h, values[0]), values, np.full(h, values[-1])])
    return np.convolve(padded, np.ones(window) / window, mode="valid")


def gpx_route(path, name: str | None = None) -> Route:
    """The route of a GPX file (module docstring)."""
    s, ele = _path_distance(gpx_points(path))
    if s[-1] < SPACING:
        raise ScenarioError(f"GPX file {Path(path).name}: the track is {s[-1]:.3g} m long; at least "
                            f"{SPACING:g} m are needed")
    x = SPACING * np.arange(int(math.floor(s[-1] / SPACING)) + 1)
    z = smooth(np.interp(x, s, ele))
    return Route(x, z, wind=np.zeros_like(x), name=name or Path(path).stem)

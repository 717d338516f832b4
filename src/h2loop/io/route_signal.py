"""Signals by distance in a scenario: a user's route for the hybrid bicycle (hybrid.md §6.1, §6.2).

Scenario forms (``grade``: they replace the built-in route ``controller.route``)::

    [signals.grade]
    kind = "route"
    file = "routes/my_ride.csv"      # a route file (io/route_file.py), relative to the scenario file

    [signals.grade]
    kind = "distance_steps"
    distances = [0.0, 320.0, 730.0, 1140.0]   # K + 1 row distances [m] from 0, strictly increasing; the last
    values = [0.0, 0.017, 0.026]              # is the route length L. K grades, value i on [x_i, x_{i+1})

Past the last row the grade is 0 (§6.1). ``[signals."speed reference"]`` and ``[signals."wind speed"]`` (the
head wind w(x) [m/s], added to ``plant.air.wind_speed`` in the drag) may be ``distance_steps`` too (value i on
[x_i, x_{i+1}), the last value past its last row), on the built-in route or a user's: the route's rows and the
signal's rows below L are merged (:func:`with_speed`, :func:`with_wind`), so the grades are unchanged. A route file's
optional ``speed reference [m/s]`` column becomes the speed reference by distance (row i on [x_i, x_{i+1}),
the last row's value past L; giving both is refused), its ``wind [m/s]`` column the head wind w(x) (the same
way), added to ``plant.air.wind_speed`` in the drag. ``controller.route_laps`` applies to a user route as to a
built-in one (a route file through :meth:`Route.laps`, so a file equal to a built-in route rides bit for bit
the same; distance steps by repeating the segments).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..core.errors import ParameterError, ScenarioError
from .route_file import Route, read_route

__all__ = ["DistanceSignal", "route_signal", "with_speed", "with_wind", "KINDS", "SIGNALS"]

KINDS = ("route", "distance_steps")
SIGNALS = ("grade", "speed reference", "wind speed")
"""The signals a scenario may give by distance."""
_FIELDS = {"route": ("kind", "file"), "distance_steps": ("kind", "distances", "values")}


@dataclasses.dataclass(frozen=True, eq=False)
class DistanceSignal:
    """A grade (and optional speed reference) by distance: a route file's :class:`Route`, or distance steps."""

    name: str
    route: Route | None = None
    distances: np.ndarray | None = None
    values: np.ndarray | None = None

    def arrays(self, laps: int = 1):
        """``(distances (K+1,), grade (K,), speed reference (K+1,) or None, wind (K+1,) or None)``, ``laps``
        laps."""
        if self.route is not None:
            r = self.route.laps(laps)
            return r.distance, r.grade, r.speed_reference, r.wind
        x, g = self.distances, self.values
        if laps == 1:
            return x, g, None, None
        climb = float(np.sum(g * np.diff(x)))
        if abs(climb) > 1e-9 * max(1.0, float(np.sum(np.abs(g) * np.diff(x)))):
            raise ScenarioError(f"signals.{self.name}: controller.route_laps = {laps} needs a closed route (net "
                                f"climb sum(G dx) = 0), this one climbs {climb:g} m")
        length = x[-1]
        return np.concatenate([x] + [x[1:] + k * length for k in range(1, laps)]), np.tile(g, laps), None, None


def _numbers(name, field, v):
    from .scenario_file import SIGNAL_LIMIT

    if not isinstance(v, list) or not v:
        raise ScenarioError(f"signals.{name}.{field} = {v!r}: valid is a non-empty list of numbers")
    for i, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, int | float):
            raise ScenarioError(f"signals.{name}.{field}[{i}] = {x!r} is not a number")
        if not (math.isfinite(x) and abs(x) <= SIGNAL_LIMIT):
            raise ParameterError(f"signals.{name}.{field}[{i}]", x, f"a finite number with |x| <= {SIGNAL_LIMIT:g}")
    return np.asarray(v, dtype=float)


def _from_file(name: str, body: dict, base: Path | None) -> DistanceSignal:
    if not isinstance(body.get("file"), str):
        raise ScenarioError(f"signals.{name}: kind 'route' needs 'file' (a route file, e.g. \"routes/ride.csv\")")
    path = Path(body["file"])
    if not path.is_absolute():
        path = (base or Path.cwd()) / path
    if path.exists() and not path.is_file():
        raise ScenarioError(f"route file {str(path)!r} is not a regular file (a folder, device or pipe)")
    return DistanceSignal(name, route=read_route(path))


def _from_steps(name: str, body: dict) -> DistanceSignal:
    for key in ("distances", "values"):
        if key not in body:
            raise ScenarioError(f"signals.{name}: kind 'distance_steps' needs '{key}'")
    x, g = _numbers(name, "distances", body["distances"]), _numbers(name, "values", body["values"])
    if x.size < 2 or x[0] != 0.0 or np.any(np.diff(x) <= 0):
        raise ParameterError(f"signals.{name}.distances", body["distances"],
                             "at least 2 row distances [m] starting at 0 and strictly increasing")
    if g.size != x.size - 1:
        raise ParameterError(f"signals.{name}.values", body["values"],
                             f"{x.size - 1} values, one per segment between the {x.size} distances")
    return DistanceSignal(name, distances=x, values=g)


def route_signal(name: str, body: dict, base: Path | None) -> DistanceSignal:
    """The signal of a ``kind = "route"`` or ``"distance_steps"`` section; ``base`` = the scenario's folder."""
    kind = body["kind"]
    if name not in SIGNALS or (name != "grade" and kind == "route"):
        raise ScenarioError(f"signals.{name}: kind {kind!r} (by distance) is for signals "
                            f"{'grade' if kind == 'route' else ', '.join(SIGNALS)}; {name!r} takes a signal of "
                            "time" + (" or distance_steps" if name in SIGNALS else ""))
    extra = sorted(set(body) - set(_FIELDS[kind]))
    if extra:
        raise ScenarioError(f"signals.{name}: kind {kind!r} does not take {extra}; it takes "
                            + ", ".join(_FIELDS[kind][1:]))
    return _from_file(name, body, base) if kind == "route" else _from_steps(name, body)


def _merged(x, signal: DistanceSignal):
    """Rows ``x`` and ``signal``'s rows below L = ``x[-1]``, the route segment of each, and ``signal``'s value at
    each (value i on [x_i, x_{i+1}), the last value past its rows)."""
    xs, vs = signal.distances, signal.values
    rows = np.union1d(x, xs[xs < x[-1]])
    seg = np.searchsorted(x, rows, side="right") - 1
    return rows, seg, vs[np.minimum(np.searchsorted(xs, rows, side="right") - 1, vs.size - 1)]


def with_speed(x, grade, v_rows, w_rows, speed: DistanceSignal):
    """The route ``(x, grade, -, wind)`` with the speed reference ``speed`` by distance: ``(x', grade', v', w')``.

    ``x'`` = the route's rows and the speed's rows below L = ``x[-1]``; each new row keeps the grade and wind of
    the route segment holding it and the speed of the speed segment holding it (the last value past its rows).
    """
    if v_rows is not None:
        raise ScenarioError(f"signals.{speed.name}: the route file already gives a speed reference column; "
                            "give one of the two")
    rows, seg, v = _merged(x, speed)
    return rows, np.asarray(grade)[seg[:-1]], v, None if w_rows is None else np.asarray(w_rows)[seg]


def with_wind(x, grade, v_rows, w_rows, wind: DistanceSignal):
    """The route ``(x, grade, speed, -)`` with the head wind ``wind`` by distance: ``(x', grade', v', w')``, rows
    merged as in :func:`with_speed` (grade and speed reference of the route segment, wind of the wind segment)."""
    if w_rows is not None:
        raise ScenarioError(f"signals.{wind.name}: the route file already gives a wind [m/s] column; give one of "
                            "the two")
    rows, seg, w = _merged(x, wind)
    return rows, np.asarray(grade)[seg[:-1]], None if v_rows is None else np.asarray(v_rows)[seg], w

"""Route files: distance, elevation and optional wind and speed reference along a path (hybrid.md §6.2).

A route file is UTF-8 CSV, ``#`` comment lines, then one header row with the exact labels ``distance [m]``,
``elevation [m]`` (required), ``wind [m/s]``, ``speed reference [m/s]`` (optional), then one row per point.
Distance starts at 0 and strictly increases; the length is the last distance. Segment ``i`` covers
``[x_i, x_{i+1})`` with grade ``G_i = (z_{i+1} − z_i)/(x_{i+1} − x_i)`` (so the slope work is exactly
``M g Δz``) and the wind and speed of row ``i``.

:data:`REFERENCE_ROUTES` holds the spec's two reference routes (§6.4), shipped as ``scenarios/routes/*.csv``.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from pathlib import Path

import numpy as np

from ..core.errors import ScenarioError
from .atomic import write_text

__all__ = ["Route", "read_route", "write_route", "format_route", "reference_route", "REFERENCE_ROUTES", "LABELS"]

LABELS = ("distance [m]", "elevation [m]", "wind [m/s]", "speed reference [m/s]")
_R1 = ((0.0, 0.0), (320.0, 0.0), (730.0, 6.97), (1140.0, 17.63))
REFERENCE_ROUTES = {
    "hung2020_staircase": _R1,
    "hung2020_hills": _R1 + ((1550.0, 6.97), (1960.0, 0.0), (2280.0, 0.0)),
}
"""Rows (distance [m], elevation [m]) of R1 (flat, 1.7 %, 2.6 %) and R2 (one lap: R1 and its mirror)."""


@dataclasses.dataclass(frozen=True)
class Route:
    """A route: row distances and elevations [m], optional wind [m/s] and speed reference [m/s] per row."""

    distance: np.ndarray
    elevation: np.ndarray
    wind: np.ndarray | None = None
    speed_reference: np.ndarray | None = None
    name: str = "route"

    @property
    def length(self) -> float:
        """L = the last distance [m]."""
        return float(self.distance[-1])

    @property
    def grade(self) -> np.ndarray:
        """``G_i = Δz/Δx`` of each segment (K values for K + 1 rows)."""
        return np.diff(self.elevation) / np.diff(self.distance)

    def laps(self, n: int) -> Route:
        """The route ridden ``n`` times (its end elevation must equal its start)."""
        if n == 1:
            return self
        if abs(self.elevation[-1] - self.elevation[0]) > 1e-9:
            raise ScenarioError(f"route {self.name}: laps need a closed route (end elevation = start)")
        x = np.concatenate([self.distance] + [self.distance[1:] + k * self.length for k in range(1, n)])
        z = np.concatenate([self.elevation] + [self.elevation[1:]] * (n - 1))
        def rep(a):
            return None if a is None else np.concatenate([a] + [a[1:]] * (n - 1))

        return Route(x, z, rep(self.wind), rep(self.speed_reference), f"{self.name} x{n}")


def reference_route(name: str, laps: int = 1) -> Route:
    """One of :data:`REFERENCE_ROUTES` (``laps`` times)."""
    if name not in REFERENCE_ROUTES:
        from ..core.errors import UnknownNameError

        raise UnknownNameError("reference route", name, REFERENCE_ROUTES)
    rows = np.asarray(REFERENCE_ROUTES[name], dtype=float)
    return Route(rows[:, 0], rows[:, 1], name=name).laps(laps)


def _number(text, path, line, label):
    try:
        v = float(text)
    except ValueError:
        raise ScenarioError(f"{path}: line {line}: {label} = {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ScenarioError(f"{path}: line {line}: {label} = {text!r} is not finite")
    return v


def read_route(path) -> Route:
    """Read and check a route file (module docstring); errors name the file, the line and the label."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a leading byte-order mark is not part of the header
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"cannot read route file {path}: {e}") from None
    lines = [(i + 1, s) for i, s in enumerate(text.splitlines()) if s.strip() and not s.lstrip().startswith("#")]
    if not lines:
        raise ScenarioError(f"{path}: no header row (expected {LABELS[0]!r}, {LABELS[1]!r}, ...)")
    header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
    unknown = [h for h in header if h not in LABELS]
    missing = [h for h in LABELS[:2] if h not in header]
    if unknown or missing or len(set(header)) != len(header):
        raise ScenarioError(f"{path}: header {header}: labels must be {LABELS[0]!r}, {LABELS[1]!r} and optionally "
                            f"{LABELS[2]!r}, {LABELS[3]!r} (unknown {unknown}, missing {missing})")
    cols = {h: [] for h in header}
    for line, row in lines[1:]:
        cells = next(csv.reader([row]))
        if len(cells) != len(header):
            raise ScenarioError(f"{path}: line {line}: {len(cells)} values for {len(header)} columns")
        for h, c in zip(header, cells, strict=True):
            cols[h].append(_number(c.strip(), path, line, h))
    x = np.asarray(cols["distance [m]"])
    if x.size < 2 or x[0] != 0.0 or np.any(np.diff(x) <= 0):
        raise ScenarioError(f"{path}: distance [m] must start at 0 and strictly increase over at least 2 rows")
    opt = {h: np.asarray(cols[h]) if h in cols else None for h in LABELS[2:]}
    return Route(x, np.asarray(cols["elevation [m]"]), opt["wind [m/s]"], opt["speed reference [m/s]"],
                 path.stem)


def format_route(route: Route, comment: str = "") -> str:
    """The CSV text of ``route`` (numbers as the shortest round-tripping decimals)."""
    buf = io.StringIO()
    for c in comment.splitlines():
        buf.write(f"# {c}\n")
    cols = [("distance [m]", route.distance), ("elevation [m]", route.elevation),
            ("wind [m/s]", route.wind), ("speed reference [m/s]", route.speed_reference)]
    cols = [(h, a) for h, a in cols if a is not None]
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([h for h, _ in cols])
    for i in range(route.distance.size):
        w.writerow([repr(float(a[i])) for _, a in cols])
    return buf.getvalue()


def write_route(path, route: Route, comment: str = "") -> Path:
    """Write ``route`` as a route file (atomically)."""
    return write_text(path, format_route(route, comment))

"""``h2loop route import TRACK.gpx --out ROUTE.csv``: a GPS track as a route file (hybrid.md §6.3).

The route file (io/route_file.py) is written atomically, and only when the GPX file validates: a bad file prints
one line ``h2loop: error: ...``, exits with status 2 and writes nothing. A scenario rides it with
``[signals.grade] kind = "route"``, ``file = "ROUTE.csv"``.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["add_route_parser"]


def add_route_parser(sub) -> None:
    """Register ``route`` (with its action ``import``) on the sub-parsers of ``h2loop``."""
    rt = sub.add_parser("route", help="route files: import a GPX track",
                        description="Route files for the hybrid bicycle (distance, elevation). See "
                        "`h2loop route import --help`.")
    rsub = rt.add_subparsers(dest="route_command", metavar="ACTION")
    ri = rsub.add_parser("import", help="convert a GPX track into a route file",
                         description="Convert a GPX 1.1 track (trk/trkseg/trkpt, else rte/rtept; every point with "
                         "<ele>) into a route CSV: haversine distance, points < 0.5 m apart dropped, elevation "
                         "resampled every 10 m and smoothed by a centred 11-point (110 m) moving average, wind 0.")
    ri.add_argument("gpx", help="GPX file")
    ri.add_argument("--out", required=True, help="route file to write (.csv)")
    ri.add_argument("--name", help="route name in the file's comment (default: the GPX file's name)")
    ri.set_defaults(func=_cmd_route_import)

    def usage(args):
        rt.print_help()
        return 2

    rt.set_defaults(func=usage)


def _cmd_route_import(args):
    from ..core.errors import ParameterError
    from ..io.gpx_route import gpx_route
    from ..io.route_file import write_route
    from .console import console

    gpx, out = Path(args.gpx), Path(args.out)
    if out.suffix.lower() != ".csv":
        raise ParameterError("--out", str(out), "a route file name ending in .csv")
    if out.is_dir():
        raise ParameterError("--out", str(out), "a file name, not an existing folder")
    if out.exists() and gpx.exists() and out.resolve() == gpx.resolve():
        raise ParameterError("--out", str(out), "a file other than the GPX file")
    route = gpx_route(gpx, name=args.name)
    comment = (f"Route {args.name or gpx.stem}, imported from {gpx.name} (GPX): haversine distance, elevation "
               "resampled every 10 m and smoothed over 11 points (110 m).\n"
               f"Length {route.length:g} m, climb {float(route.elevation[-1] - route.elevation[0]):+.2f} m.")
    path = write_route(out, route, comment)
    console.print(f"[bold]{gpx.name}[/]: {route.length:g} m, {route.distance.size} rows -> {path}")
    return 0

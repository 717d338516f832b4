"""The ``h2loop`` command: run, params, reproduce, demo.

User mistakes (bad files, keys, values) print one line ``h2loop: error: ...`` and exit with status 2, with no
traceback and nothing written to ``--out``.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    from .. import __version__

    p = argparse.ArgumentParser(prog="h2loop", description="Simulate hydrogen and fuel-cell systems and "
                                "design their control loops.")
    p.add_argument("--version", action="version", version=f"h2loop {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    r = sub.add_parser("run", help="simulate one scenario file", description="Simulate a scenario file and "
                       "write trajectory.parquet, trajectory.csv, summary.json and overview.png to --out.")
    r.add_argument("scenario", help="scenario file (TOML)")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key of the scenario file, e.g. plant.stack.cells=30 (repeatable)")
    r.set_defaults(func=_cmd_run)

    pr = sub.add_parser("params", help="list or show parameter sets",
                        description="List the registered parameter sets or show one with units and sources.")
    psub = pr.add_subparsers(dest="params_command", metavar="ACTION")
    pl = psub.add_parser("list", help="list parameter sets", description="List the parameter sets.")
    pl.set_defaults(func=_cmd_params_list)
    ps = psub.add_parser("show", help="show one parameter set", description="Show every parameter of a set.")
    ps.add_argument("name", help="parameter set, e.g. hung2020")
    ps.set_defaults(func=_cmd_params_show)
    pr.set_defaults(func=lambda a: _usage(pr))

    rp = sub.add_parser("reproduce", help="reproduce a seed study", description="Reproduce a study's tables "
                        "and figures next to the published numbers (comparison.csv, report.md, figures).")
    rp.add_argument("study", help="hung2020, maghfiroh2020, garcia2012 or all")
    rp.add_argument("--out", required=True, help="output folder")
    rp.add_argument("--quick", action="store_true", help="reduced runs (seconds instead of minutes)")
    rp.set_defaults(func=_cmd_reproduce)

    d = sub.add_parser("demo", help="the main job: reproduce all studies into one report",
                       description="Reproduce all studies into one report and print where it is.")
    d.add_argument("--out", default="results", help="output folder (default: results)")
    d.add_argument("--quick", action="store_true", help="reduced runs")
    d.set_defaults(func=_cmd_demo)
    return p


def _usage(parser):
    parser.print_help()
    return 2


def main(argv=None) -> int:
    """Entry point of the ``h2loop`` command; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    from ..core.errors import H2loopError

    try:
        return int(args.func(args) or 0)
    except H2loopError as e:
        print(f"h2loop: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("h2loop: interrupted", file=sys.stderr)
        return 130


def _enable_cache():
    from .cache import enable_compilation_cache

    enable_compilation_cache()


def _cmd_run(args):
    from pathlib import Path

    from ..io import load_scenario, parse_overrides, run_spec, write_run
    from .console import console

    spec = load_scenario(args.scenario, parse_overrides(args.overrides))
    _enable_cache()
    with console.status(f"simulating {Path(args.scenario).name} ..."):
        system, traj, summary = run_spec(spec)
    paths = write_run(args.out, system, traj, summary)
    console.print(f"[bold]{spec.params.name}[/]: {spec.scenario.duration:g} s simulated in "
                  f"{summary['wall time [s]']:.2f} s ({summary['solver']})")
    for name, path in paths.items():
        console.print(f"  {name:20s} {path}")
    return 0


def _cmd_params_list(args):
    from .. import params
    from .console import console

    for name in params.names():
        ps = params.load(name)
        console.print(f"{name:24s} system={ps.system:16s} {ps.description}")
    return 0


def _cmd_params_show(args):
    from .. import params
    from .console import console

    ps = params.load(args.name)
    console.print(f"[bold]{ps.name}[/] (system {ps.system}): {ps.description}\nsource: {ps.source}\n")
    width = max(len(k) for k in ps.keys())
    for key, p in ps.parameters.items():
        tag = f" [{p.tag}]" if p.tag else ""
        src = f" ({p.source})" if p.source else ""
        console.print(f"{key:{width}s} = {p.value!r} {p.unit}   valid {p.valid}{tag}{src}  {p.description}",
                      soft_wrap=True, markup=False)
    return 0


def _cmd_reproduce(args):
    from .reproduce import reproduce

    _enable_cache()
    reproduce(args.study, args.out, quick=args.quick)
    return 0


def _cmd_demo(args):
    from .reproduce import reproduce

    _enable_cache()
    reproduce("all", args.out, quick=args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())

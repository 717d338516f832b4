"""The ``h2loop`` command: run, params, reproduce, study, sweep, fit, demo, route.

User mistakes (bad files, keys, values) print one line ``h2loop: error: ...`` and exit with status 2, with no
traceback and nothing written to ``--out``.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    from .. import __version__
    from .route import add_route_parser

    p = argparse.ArgumentParser(prog="h2loop", description="Simulate hydrogen and fuel-cell systems and "
                                "design their control loops.")
    p.add_argument("--version", action="version", version=f"h2loop {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for add in (_add_run, _add_params, _add_reproduce, _add_study, _add_sweep, _add_fit, _add_demo,
                add_route_parser):
        add(sub)
    return p


def _out(parser, help="output folder"):
    parser.add_argument("--out", required=True, help=help)


def _overrides(parser, help):
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help=help)


def _quick(parser, help="reduced runs (seconds instead of minutes)"):
    parser.add_argument("--quick", action="store_true", help=help)


def _add_run(sub):
    r = sub.add_parser("run", help="simulate one scenario file", description="Simulate a scenario file and "
                       "write trajectory.parquet, trajectory.csv, summary.json and overview.png to --out.")
    r.add_argument("scenario", help="scenario file (TOML)")
    _out(r)
    _overrides(r, "override a key of the scenario file, e.g. plant.stack.cells=30 (repeatable)")
    r.set_defaults(func=_cmd_run)


def _add_params(sub):
    pr = sub.add_parser("params", help="list or show parameter sets",
                        description="List the registered parameter sets or show one with units and sources.")
    psub = pr.add_subparsers(dest="params_command", metavar="ACTION")
    pl = psub.add_parser("list", help="list parameter sets", description="List the parameter sets.")
    pl.set_defaults(func=_cmd_params_list)
    ps = psub.add_parser("show", help="show one parameter set", description="Show every parameter of a set.")
    ps.add_argument("name", help="parameter set, e.g. hung2020, or a parameter-set file, e.g. my_set.toml")
    ps.set_defaults(func=_cmd_params_show)
    pr.set_defaults(func=lambda a: _usage(pr))


def _add_reproduce(sub):
    rp = sub.add_parser("reproduce", help="reproduce a seed study", description="Reproduce a study's tables "
                        "and figures next to the published numbers (comparison.csv, report.md, figures).")
    rp.add_argument("study", help="hung2020, maghfiroh2020, garcia2012, ethanol_bicycle, hybrid_bicycle or all")
    _out(rp)
    _quick(rp)
    rp.set_defaults(func=_cmd_reproduce)


def _add_study(sub):
    st = sub.add_parser("study", help="run one of h2loop's studies (e.g. ethanol_bicycle)",
                        description="Run a study into --out/<study>: summary, comparison.csv, report.md, figures "
                        "(the same studies as reproduce; ethanol_bicycle is the whole ethanol-to-wheel chain; "
                        "hybrid_bicycle runs its design sweeps through h2loop sweep, into OUT/hybrid_bicycle/sweeps).")
    st.add_argument("study", help="ethanol_bicycle, hybrid_bicycle, hung2020, maghfiroh2020 or garcia2012")
    _out(st)
    _quick(st)
    st.set_defaults(func=_cmd_reproduce)


def _add_sweep(sub):
    sw = sub.add_parser("sweep", help="run a design sweep (or: sweep summary DIR, sweep plot DIR)",
                        description="Run every design of a sweep file as chunked, vmapped simulations; results "
                        "go to a Parquet dataset in --out, one row per design. Re-running finishes an "
                        "interrupted sweep without recomputing. See also `h2loop sweep summary --help` and "
                        "`h2loop sweep plot --help`.")
    sw.add_argument("sweep", help="sweep file (TOML)")
    _out(sw, "output folder (the dataset)")
    _overrides(sw, "override a key of the sweep file, e.g. chunk_size=64")
    g = sw.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="N", help="start a local Dask cluster of N worker processes")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="use an existing dask.distributed cluster")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    sw.add_argument("--replace", action="store_true", help="discard the results of another sweep in --out "
                    "(without it, a folder holding another sweep is refused)")
    sw.set_defaults(func=_cmd_sweep)


def _add_fit(sub):
    f = sub.add_parser("fit", help="fit parameters to measured data", description="Fit the free parameters "
                       "of a fit file to its measured data by Levenberg-Marquardt with exact gradients through "
                       "the closed loop; write fit.json, fit.png and parameters.toml (the fitted set) to --out.")
    f.add_argument("fit", help="fit file (TOML)")
    _out(f)
    _overrides(f, "override a key of the fit file, e.g. options.starts=16 (repeatable)")
    f.set_defaults(func=_cmd_fit)


def _add_demo(sub):
    d = sub.add_parser("demo", help="the main job: reproduce all studies into one report",
                       description="Reproduce all studies into one report and print where it is: the seed "
                       "papers in full, the hybrid and ethanol-chain studies in their reduced form (`h2loop "
                       "reproduce NAME` runs those in full).")
    d.add_argument("--out", default="results", help="output folder (default: results)")
    _quick(d, "reduced runs of every study")
    d.add_argument("--jobs", type=int, metavar="N", help="studies run side by side in N worker processes "
                   "(default: one per core; 1 runs them one after another in this process)")
    d.set_defaults(func=_cmd_demo)


def _sweep_tool_parser(tool: str) -> argparse.ArgumentParser:
    """``h2loop sweep summary`` and ``h2loop sweep plot``: parsers of their own (no hidden sub-commands)."""
    if tool == "summary":
        ss = argparse.ArgumentParser(prog="h2loop sweep summary",
                                     description="Print the best designs of a sweep by a metric.")
        ss.add_argument("dir", help="the sweep's output folder")
        ss.add_argument("--best", required=True, metavar="METRIC", help="metric to rank by (smallest first)")
        ss.add_argument("--max", action="store_true", help="largest first")
        ss.add_argument("-n", type=int, default=10, help="how many designs (default 10)")
        ss.set_defaults(func=_cmd_sweep_summary)
        return ss
    sp = argparse.ArgumentParser(prog="h2loop sweep plot", description="Heat map of a metric over two "
                                 "parameters and a parallel-coordinates plot.")
    sp.add_argument("dir", help="the sweep's output folder")
    sp.add_argument("--metric", required=True, help="metric to show")
    sp.add_argument("--x", required=True, help="parameter on the x axis")
    sp.add_argument("--y", required=True, help="parameter on the y axis")
    sp.set_defaults(func=_cmd_sweep_plot)
    return sp


def _usage(parser):
    parser.print_help()
    return 2


def main(argv=None) -> int:
    """Entry point of the ``h2loop`` command; returns the exit status.

    Without ``argv`` (the ``h2loop`` command itself, its arguments from ``sys.argv``) the process ends here
    once the command is done (:func:`h2loop.cli.exit.end_process`); with ``argv`` (a call from Python) it returns.
    """
    if argv is None:
        from .exit import end_process

        end_process(_main(sys.argv[1:]))
    return _main(list(argv))


def _main(argv: list) -> int:
    if len(argv) >= 2 and argv[0] == "sweep" and argv[1] in ("summary", "plot"):
        parser = _sweep_tool_parser(argv[1])
        argv = argv[2:]
    else:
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
    except RuntimeError as e:  # XLA's RESOURCE_EXHAUSTED: too much for this machine's memory, said in one line
        if "RESOURCE_EXHAUSTED" not in str(e):
            raise
        print(f"h2loop: error: out of memory ({str(e).split(':', 2)[-1].strip()[:120]}): lower chunk_size, "
              "lengthen simulation.log_interval or shorten the duration", file=sys.stderr)
        return 2


def _enable_cache():
    from .cache import enable_compilation_cache

    enable_compilation_cache()


def _cmd_run(args):
    from pathlib import Path

    from ..io import load_scenario, parse_overrides
    from ..io.outdir import check_out_dir
    from ..run import RUN_FILES, run_spec, write_run

    spec = load_scenario(args.scenario, parse_overrides(args.overrides))
    check_out_dir(args.out, RUN_FILES)  # before simulating: a bad --out costs nothing
    _enable_cache()
    if sys.stderr.isatty():  # plain lines (rich costs a small run 0.1 s); a failing run prints its error only
        print(f"simulating {Path(args.scenario).name} ...", file=sys.stderr, flush=True)
    system, traj, summary = run_spec(spec)
    paths = write_run(args.out, system, traj, summary)
    print(f"{spec.params.name}: {spec.scenario.duration:g} s simulated in {summary['wall time [s]']:.2f} s "
          f"({summary['solver']})")
    for name, path in paths.items():
        print(f"  {name:20s} {path}")
    return 0


def _cmd_fit(args):
    import time
    from pathlib import Path

    from ..fitting import fit, load_fit
    from ..fitting.output import check_fit_out
    from ..io import parse_overrides
    from .console import console

    spec = load_fit(args.fit, parse_overrides(args.overrides))
    check_fit_out(args.out)
    _enable_cache()
    t0 = time.perf_counter()
    with console.status(f"fitting {Path(args.fit).name} ..."):
        res = fit(spec, args.out)
    console.print(f"[bold]{Path(args.fit).name}[/]: {res.status} after {res.iterations} iterations, cost "
                  f"{res.cost:.6g} ({time.perf_counter() - t0:.1f} s)")
    for key, v, (lo, hi) in zip(res.keys, res.values, res.ci95, strict=True):
        console.print(f"  {key} = {v:.6g}   95 % CI [{lo:.6g}, {hi:.6g}]", markup=False)
    for line in res.target_lines():
        console.print(line, markup=False)
    for w in res.warnings:
        print(f"h2loop: warning: {w}", file=sys.stderr)
    for name in ("fit.json", "fit.png", "parameters.toml"):
        console.print(f"  {name:20s} {Path(args.out) / name}")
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

    ps = params.resolve(args.name)
    console.print(f"[bold]{ps.name}[/] (system {ps.system}): {ps.description}\nsource: {ps.source}\n")
    width = max(len(k) for k in ps.keys())
    for key, p in ps.parameters.items():
        tag = f" [{p.tag}]" if p.tag else ""
        src = f" ({p.source})" if p.source else ""
        console.print(f"{key:{width}s} = {p.value!r} {p.unit}   valid {p.valid}{tag}{src}  {p.description}",
                      soft_wrap=True, markup=False)
    return 0


def _cmd_sweep(args):
    from ..io import parse_overrides
    from ..io.outdir import check_out_dir
    from ..sweep import load_sweep, run_sweep
    from ..sweep.driver import check_workers
    from .console import console

    check_workers(args.workers)
    overrides = parse_overrides(args.overrides)
    spec = load_sweep(args.sweep, overrides)
    check_out_dir(args.out)
    _enable_cache()
    backend = "dask" if (args.workers is not None or args.scheduler is not None) else "local"
    rep = run_sweep(spec, args.out, backend=backend, workers=args.workers, scheduler=args.scheduler,
                    progress=not args.no_progress, overrides=overrides, replace=args.replace)
    console.print(f"{rep.total} designs: {rep.skipped} already done, {rep.computed} computed "
                  f"({rep.failed} failed, {rep.invalid} invalid) in {rep.wall_s:.1f} s "
                  f"({rep.designs_per_s:.1f} designs/s, {backend} backend) → {rep.out_dir}/results")
    return 0


def _cmd_sweep_summary(args):
    import pandas as pd

    from ..core.errors import ParameterError
    from ..sweep import best_designs
    from .console import console

    if args.n < 1:
        raise ParameterError("-n", args.n, "a whole number >= 1 (how many designs to list)")
    df = _load(args.dir).frame
    best = best_designs(df, args.best, n=args.n, maximize=args.max, where=args.dir)
    counts = df["status"].value_counts().to_dict()
    console.print(f"{len(df)} designs recorded: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    with pd.option_context("display.width", 200, "display.max_columns", 50):
        console.print(best.to_string(index=False), markup=False)
    return 0


def _cmd_sweep_plot(args):
    from pathlib import Path

    from ..core.errors import H2loopError, UnknownNameError
    from ..plot.sweep import heatmap, parallel_coordinates
    from ..sweep.summary import metric_columns, parameter_columns
    from .console import console

    df = _load(args.dir).frame
    if df.empty:
        raise H2loopError(f"no results in {args.dir}")
    if args.metric not in metric_columns(df):
        raise UnknownNameError("metric", args.metric, metric_columns(df))
    params = parameter_columns(df)
    for axis in (args.x, args.y):
        if axis not in params:
            raise UnknownNameError("varied parameter", axis, params)
    out = Path(args.dir)
    try:
        h = heatmap(df, args.x, args.y, args.metric, out / f"heatmap_{_safe(args.metric)}.png")
        pc = parallel_coordinates(df, params, args.metric, out / f"parallel_{_safe(args.metric)}.png")
    except OSError as e:
        raise H2loopError(f"cannot write the plots into {str(out)!r}: {e.strerror or e}") from None
    console.print(f"{h}\n{pc}")
    return 0


def _load(folder):
    """The sweep's results, with a warning line for the part files that were skipped."""
    from pathlib import Path

    from ..core.errors import H2loopError
    from ..sweep.dataset import load_results
    from ..sweep.folder import RECORD

    if not folder:
        raise H2loopError("the sweep folder is '' (an empty name): give the --out folder of an `h2loop sweep` run")
    if not Path(folder).is_dir():
        why = "is not a folder" if Path(folder).exists() else "does not exist"
        raise H2loopError(f"{folder!r} {why}: give the --out folder of an `h2loop sweep` run")
    if not (Path(folder) / RECORD).is_file() and not (Path(folder) / "results").is_dir():
        raise H2loopError(f"{folder!r} is not a sweep folder (no {RECORD}): give the --out folder of an "
                          "`h2loop sweep` run")
    res = load_results(folder)
    if res.skipped:
        print(f"h2loop: warning: {res.skipped_note()}", file=sys.stderr)
    return res


def _safe(name):
    return "".join(ch if ch.isalnum() else "_" for ch in name)


def _cmd_reproduce(args, study=None, quick=None, jobs=1):
    """``h2loop reproduce STUDY``, ``h2loop study STUDY`` and (every study, ``quick`` per study, ``jobs`` worker
    processes) ``h2loop demo``."""
    from ..io.outdir import check_out_dir
    from .reproduce import reproduce

    check_out_dir(args.out)
    if jobs == 1:
        _enable_cache()  # the workers enable it in their own processes
    reproduce(study or args.study, args.out, quick=args.quick if quick is None else quick, jobs=jobs)
    return 0


def _cmd_demo(args):
    from ..core.errors import ParameterError
    from .reproduce import default_jobs, demo_modes

    if args.jobs is not None and args.jobs < 1:
        raise ParameterError("--jobs", args.jobs, "a whole number >= 1 (worker processes)")
    return _cmd_reproduce(args, "all", quick=demo_modes(args.quick), jobs=args.jobs or default_jobs())


if __name__ == "__main__":
    main()

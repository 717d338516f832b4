"""``h2loop.fit``: a fit file (or a built system and data) → fitted parameters with intervals.

The path is the scenario's own: the fit file names a scenario, the scenario its parameter set, the set its
system; the free keys are numbers of that system's binding, the matched columns its trajectory's.
"""

from __future__ import annotations

import numpy as np

from ..io.table_signal import read_table
from ..run import prepare
from .cases import Case
from .gradient import Gradient
from .problem import make_cases_problem, make_problem
from .result import FitResult
from .solve import solve
from .spec import FitSpec, load_fit
from .stats import identifiability

__all__ = ["fit", "fit_system", "fit_cases"]


def fit(fit_file, out=None, *, overrides: dict | None = None) -> FitResult:
    """Fit the free parameters of a fit file to its data; with ``out``, write the fit folder.

    Parameters
    ----------
    fit_file : str, Path or FitSpec
        The fit file (format in :mod:`h2loop.fitting.spec`), or one already loaded with :func:`load_fit`.
    out : str or Path, optional
        Folder for ``fit.json``, ``fit.png`` and ``parameters.toml`` (the fitted parameter set, tag ``C``),
        written as one set (nothing is written when the fit fails).
    overrides : dict, optional
        Dotted keys of the fit file to replace (``{"options.starts": 8}``).

    Returns
    -------
    FitResult

    See Also
    --------
    fit_system : the same fit of a built system to data in memory.
    h2loop.fitting.spec : the fit file's format.

    Examples
    --------
    The textbook first-order lag under its PI loop (time constant 5 s) makes the data; a fit of the time
    constant started at 3 s finds 5 s again in a few Levenberg-Marquardt steps:

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> import h2loop
    >>> from h2loop.io import load_scenario
    >>> from h2loop.run import prepare
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "lag.toml").write_text('''params = "textbook_first_order"
    ... [signals.reference]
    ... kind = "step"
    ... time = 0.0
    ... before = 0.0
    ... after = 1.0
    ... [simulation]
    ... duration = 5.0
    ... step = 0.1''')
    >>> system, scenario = prepare(load_scenario(d / "lag.toml"))
    >>> tr = h2loop.simulate(system.plant, system.controllers, scenario)
    >>> np.savetxt(d / "data.csv", np.c_[tr.t, tr["output [-]"]], delimiter=",",
    ...            header="time [s],output [-]", comments="")
    >>> _ = (d / "fit.toml").write_text('''scenario = "lag.toml"
    ... data = "data.csv"
    ... [free."plant.time_constant"]
    ... start = 3.0
    ... [match."output [-]"]
    ... weight = 1.0''')
    >>> result = h2loop.fit(d / "fit.toml")
    >>> result.keys, result.values.round(6).tolist(), result.status, result.iterations < 20
    (('plant.time_constant',), [5.0], 'converged', True)
    """
    spec = fit_file if isinstance(fit_file, FitSpec) else load_fit(fit_file, overrides)
    if out is not None:
        from .output import check_fit_out

        check_fit_out(out)
    data = read_table(spec.data_path, ["time [s]", *spec.match]) if spec.data_path is not None else None
    o = spec.options
    result = fit_cases(build_cases(spec), spec.free, spec.targets, data=data, match=spec.match, main=spec.main,
                       starts=o.starts, seed=o.seed, max_steps=o.max_steps, rtol=o.rtol, atol=o.atol,
                       gradient=o.as_gradient())
    if out is not None:
        from .output import write_fit

        write_fit(out, spec, result)
    return result


def build_cases(spec: FitSpec) -> dict:
    """``label -> Case`` of a fit file's scenarios. Scenarios of one file that differ only in numbers of the
    system's binding (a cell count, a pressure, a controller switch) share one build, those numbers fixed per
    case, and so run as one batch; any other scenario is built as it is."""
    from collections import Counter

    def split(c):
        numeric = {k: v for k, v in c.overrides.items() if k in c.spec.params.parameters}
        rest = {k: v for k, v in c.overrides.items() if k not in numeric}
        return numeric, (str(c.path), repr(sorted(rest.items()))), rest

    count = Counter(split(c)[1] for c in spec.cases.values())
    built: dict = {}
    cases = {}
    for label, c in spec.cases.items():
        numeric, key, rest = split(c)
        if count[key] > 1 and key not in built:
            built[key] = prepare(_scenario_spec(c.path, rest))
        system, scenario = built.get(key, (None, None))
        if system is None or system.binding is None or not all(k in system.binding for k in numeric):
            cases[label] = Case(*prepare(c.spec))  # alone, or a structural key: built as it is
        else:
            cases[label] = Case(system, scenario, {k: c.spec.params[k] for k in numeric})  # validated values
    return cases


def _scenario_spec(path, overrides):
    from ..core.tomlfile import read_toml
    from ..io.scenario_file import apply_overrides, scenario_from_dict

    raw, text = read_toml(path, "scenario file")
    return scenario_from_dict(apply_overrides(raw, overrides), source=text, name=path.name, base=path.parent)


def fit_system(system, scenario, data: dict | None, free: dict, match: dict, *, targets: dict | None = None,
               **options) -> FitResult:
    """Fit ``free`` parameters of a built ``system`` so that its ``match`` columns follow ``data``.

    Parameters
    ----------
    system : System
        A built system with a parameter binding (``h2loop.systems.build``).
    scenario : Scenario
        The run, with the system's signals and initial state (``h2loop.run.prepare``).
    data : dict or None
        ``"time [s]"`` and each matched column (arrays of one length, times within the run); None when only
        scalar targets are fitted.
    free : dict
        ``key -> (start, lo, hi)`` (bounds may be ``±inf``), start strictly inside.
    match : dict
        ``column label -> weight``.
    targets : dict, optional
        Scalar targets on summary numbers of the run: ``name ->`` :class:`~h2loop.fitting.targets.Target`
        (a statistic over the run or a window, or its gain against another), or ``(column, statistic, value,
        weight)`` with statistic ``"final"``, ``"mean"``, ``"max"`` or ``"min"`` of the logged column.
    **options
        ``starts``, ``seed`` (multistart count and seed of the Latin hypercube), ``max_steps``, ``rtol``,
        ``atol`` (the optimiser's step limit and tolerances), ``gradient``: see :func:`fit_cases`.
    """
    problem = make_problem(system, scenario, free, match, data, targets, options.pop("gradient", None))
    return _solve(problem, **options)


def fit_cases(cases: dict, free: dict, targets: dict, *, data: dict | None = None, match: dict | None = None,
              main: str | None = None, starts: int = 1, seed: int = 0, max_steps: int = 200, rtol: float = 1e-8,
              atol: float = 1e-10, gradient: Gradient | None = None) -> FitResult:
    """Fit ``free`` parameters shared by several scenarios to scalar targets on each (and data on one).

    Parameters
    ----------
    cases : dict
        ``label -> Case(system, scenario, fixed)`` (:class:`h2loop.fitting.cases.Case`): ``fixed`` are binding
        numbers of that case alone; cases sharing one system and scenario object run as one vmapped batch.
    free : dict
        ``key -> (start, lo, hi)``, a number of every case's binding.
    targets : dict
        ``name -> Target``, each statistic naming its case (``Stat(column, statistic, window, scenario)``).
    data, match, main
        Measured columns matched against case ``main`` (optional).
    starts, seed, max_steps, rtol, atol
        Multistart count and seed of the Latin hypercube; the optimiser's step limit and tolerances.
    gradient : Gradient, optional
        Forward or reverse mode, checkpointed ticks, diffrax's adjoint (:mod:`h2loop.fitting.gradient`);
        default: forward mode, reverse mode on diffrax's solvers.
    """
    problem = make_cases_problem(cases, free, match, data, targets, main, gradient)
    return _solve(problem, starts=starts, seed=seed, max_steps=max_steps, rtol=rtol, atol=atol)


def _solve(problem, starts: int = 1, seed: int = 0, max_steps: int = 200, rtol: float = 1e-8,
           atol: float = 1e-10) -> FitResult:
    sol = solve(problem, starts=starts, seed=seed, max_steps=max_steps, rtol=rtol, atol=atol)
    _check_finite(problem, sol)
    st = identifiability(problem.keys, sol.theta, sol.residuals, sol.jacobian)
    targets = {}
    if problem.targets:
        import jax

        reached = np.asarray(jax.jit(problem.statistics)(jax.numpy.asarray(sol.theta)))
        targets = {name: t.as_dict() | {"fitted": float(got)}
                   for (name, t), got in zip(problem.targets.items(), reached, strict=True)}
    return FitResult(problem.keys, sol.theta, problem.start, st["ci95"], st["correlation"], sol.cost,
                     sol.iterations, sol.status, st["warnings"], st, problem, sol, targets)


def _check_finite(problem, sol):
    """No answer from a simulation that failed: every start ended where the run is not finite."""
    from ..core.errors import SimulationError
    from .problem import NONFINITE_RESIDUAL

    bad = ~np.isfinite(sol.residuals) | (np.abs(sol.residuals) >= NONFINITE_RESIDUAL)
    if np.any(bad) or not np.all(np.isfinite(sol.jacobian)):
        values = ", ".join(f"{k} = {v:.6g}" for k, v in zip(problem.keys, sol.theta, strict=True))
        raise SimulationError(f"the fit ended where the simulation is not finite ({values}): check the starts "
                              "and bounds of the free parameters ([free.KEY] start, min, max)")

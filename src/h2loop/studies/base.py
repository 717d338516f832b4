"""The Study abstraction: declared cases, typed results, published numbers as data, one report model.

A study (PyBaMM's ``BatchStudy`` is the model) declares its :class:`~h2loop.studies.case.Case` objects, runs
them through :func:`h2loop.sim.simulate` / :func:`h2loop.sim.batch` (:func:`~h2loop.studies.case.run_case`),
turns the runs into its own typed results (a dataclass), computes the values its published numbers name
(:mod:`h2loop.studies.published`) and renders one :class:`~h2loop.studies.report.Report` to ``report.md`` and
to the HTML page. :meth:`Study.reproduce` is the whole path; a concrete study fills in the steps.
"""

from __future__ import annotations

import abc
import dataclasses
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import ClassVar

from ..core.errors import H2loopError, UnknownNameError
from ..core.parameters import ParameterSet
from ..io.atomic import write_text
from ..io.results import write_json
from ..systems.base import System
from .case import Case, run_case
from .comparison import Row, write_comparison
from .published import Published, Values, compare, load_published
from .report import Figure, Report, to_markdown
from .sweep_case import Computation, SweepCase, run_computation, run_sweep_case

__all__ = ["Study", "StudyResult"]


@dataclasses.dataclass(frozen=True)
class StudyResult:
    """What :meth:`Study.reproduce` wrote and found.

    ``results`` is the study's own typed result; ``rows`` the published-versus-reproduced comparison;
    ``report`` the report model both ``report.md`` and the page are rendered from.
    """

    name: str
    title: str
    results: object
    rows: tuple[Row, ...]
    report: Report
    folder: Path
    quick: bool
    settings: Mapping[str, object]
    causes: Mapping[str, str]
    wall_s: float

    @property
    def figures(self) -> list[Path]:
        """The figure files written, in the report's order."""
        return [self.folder / f.file for f in self.report.figures]

    @property
    def captions(self) -> dict[str, str]:
        """Figure file name → caption."""
        return {f.file: f.caption for f in self.report.figures}


class Study(abc.ABC):
    """A paper (or one of h2loop's own studies) as code: cases, results, comparison, report.

    A concrete study sets :attr:`name` and :attr:`title` and implements :meth:`cases`, :meth:`analyse`,
    :meth:`values`, :meth:`figures` and :meth:`report` (and :meth:`system` where the parameter set's own system
    is not the one); :meth:`reproduce` runs them in that order and writes ``comparison.csv``, the figures,
    ``report.md`` and (:meth:`summary`) ``summary.json`` into ``out_dir/<name>``. Published numbers come from
    ``studies/data/<name>_published.toml`` (:meth:`published`); every one of them gets a
    row, with "not computed" and the reason when :meth:`values` has none.

    Parameters
    ----------
    quick : bool
        The reduced version (shorter runs, fewer designs) the tests use.
    compare_with : tuple of str
        Further registered parameter sets: the cases run again with each, and the comparison gains one column
        per set (titled by its name) beside h2loop's value (:meth:`extra_columns`).

    Examples
    --------
    A study of the lag ``x' = -x + u`` after a unit step, whose "published" number is the analytic
    ``x(5 s) = 1 - exp(-5) = 0.99326``:

    >>> import math, tempfile
    >>> from h2loop.core import Scenario, SolverOptions, Step
    >>> from h2loop.models import LinearPlant
    >>> from h2loop.systems.base import System
    >>> from h2loop.studies import Case, Published, Report, Study
    >>> class LagStudy(Study):
    ...     name, title = "lag", "A first-order lag"
    ...     def parameters(self):
    ...         return None  # the plant carries its numbers
    ...     def published(self):
    ...         return (Published("x5", "x at 5 s", 1 - math.exp(-5), "-", "analytic", "step", "final x [-]"),
    ...                 Published("x9", "x at 9 s", 1 - math.exp(-9), "-", "analytic", "step", "x(9 s) [-]"))
    ...     def cases(self, params):
    ...         sc = Scenario(5.0, {"u": Step(0.0, 0.0, 1.0)}, solver=SolverOptions("rk4", step=0.01),
    ...                       tick=0.1)
    ...         return (Case("step", sc),)
    ...     def system(self, params):
    ...         return System(LinearPlant([[-1.0]], [[1.0]], states=[("x", "-")], inputs=[("u", "-")]))
    ...     def analyse(self, runs, params):
    ...         return float(runs["step"].trajectory["x [-]"][-1])
    ...     def values(self, results, params):
    ...         return {("step", "final x [-]"): results}
    ...     def figures(self, results, folder):
    ...         return ()
    ...     def report(self, results, rows, figures):
    ...         return Report(self.title, rows=tuple(rows))
    >>> with tempfile.TemporaryDirectory() as out:
    ...     res = LagStudy().reproduce(out)
    ...     md = (res.folder / "report.md").read_text()
    >>> [(r.quantity, round(r.reproduced, 6) if r.reproduced else r.reproduced) for r in res.rows]
    [('x at 5 s', 0.993262), ('x at 9 s', None)]
    >>> abs(res.rows[0].rel_error) < 1e-9, res.rows[1].note
    (True, "not computed: no value 'x(9 s) [-]' of case 'step'")
    >>> md.splitlines()[0], "| x at 9 s | - | 0.999877 |  |" in md
    ('# A first-order lag', True)
    """

    name: ClassVar[str]
    """The study's name: its output folder, its parameter set and its published-numbers file."""
    title: ClassVar[str]
    causes: ClassVar[Mapping[str, str]] = {}
    """The study's own causes of deviation (added to :data:`h2loop.studies.comparison.CAUSES`)."""

    def __init__(self, quick: bool = False, compare_with: tuple[str, ...] = ()):
        from .. import params as registry

        for name in compare_with:
            if name not in registry.names():
                raise UnknownNameError("parameter set (compare_with)", name, registry.names())
        self.quick = quick
        self.compare_with = tuple(compare_with)

    def parameters(self) -> ParameterSet | None:
        """The parameter set the cases run with (default: the registered set named :attr:`name`)."""
        from .. import params as registry

        return registry.load(self.name)

    def published(self) -> tuple[Published, ...]:
        """The paper's numbers (default: ``studies/data/<name>_published.toml``)."""
        return load_published(self.name)

    @abc.abstractmethod
    def cases(self, params: ParameterSet | None) -> tuple[Case | SweepCase | Computation, ...]:
        """The families of runs, in the order they run (depends on :attr:`quick`): batches (:class:`Case`),
        sweeps (:class:`~h2loop.studies.sweep_case.SweepCase`) and computations that run simulations of their
        own (:class:`~h2loop.studies.sweep_case.Computation`, e.g. an optimisation); a later one may read the
        runs of earlier ones."""

    def system(self, params: ParameterSet | None) -> System:
        """The system the cases run on, built from ``params`` (default: the system the parameter set names)."""
        from ..systems import builder

        return builder(params)(params)

    @abc.abstractmethod
    def analyse(self, runs: Mapping[str, object], params: ParameterSet | None) -> object:
        """The study's typed results from the runs by case name (:class:`CaseRun`, ``SweepRun`` or a
        computation's result)."""

    @abc.abstractmethod
    def values(self, results, params: ParameterSet | None) -> Values:
        """The values the published numbers compare with, by ``(case, metric)``."""

    @abc.abstractmethod
    def figures(self, results, folder: Path) -> tuple[Figure, ...]:
        """Write the figures into ``folder``; return them with their captions."""

    @abc.abstractmethod
    def report(self, results, rows: list[Row], figures: tuple[Figure, ...]) -> Report:
        """The report model."""

    def summary(self, results) -> dict | None:
        """The numbers written to ``summary.json`` (with the wall time), or None for no such file."""
        return None

    def settings(self, params: ParameterSet | None) -> dict:
        """The run's settings shown on the page (parameter set, solver, mode)."""
        out = {"parameter set": params.name} if params is not None else {}
        return {**out, "mode": "quick" if self.quick else "full"}

    def run(self, progress: Callable[[str], None] | None = None, folder: Path | None = None,
            params: ParameterSet | None = None) -> tuple[object, ParameterSet | None]:
        """Run every case in order and analyse the runs: ``(results, parameter set)``. Sweeps write their files
        and results into ``folder`` (the study's output folder); ``params`` replaces :meth:`parameters`."""
        say = progress or (lambda step: None)
        params = self.parameters() if params is None else params
        cases = self.cases(params)
        names = [c.name for c in cases]
        for name in names:
            if names.count(name) > 1:
                raise H2loopError(f"{type(self).__name__} declares two cases named {name!r}: give each its own")
        runs, systems = {}, {}
        for case in cases:
            if case.section:
                say(case.section)
            if isinstance(case, SweepCase):
                if folder is None:
                    raise H2loopError(f"case {case.name!r} is a sweep: give run() the folder it writes into")
                runs[case.name] = run_sweep_case(case, Path(folder), runs)
            elif isinstance(case, Computation):
                runs[case.name] = run_computation(case, runs, params)
            else:
                runs[case.name] = run_case(self.system, params, case, systems)
        return self.analyse(runs, params), params

    def reproduce(self, out_dir, progress: Callable[[str], None] | None = None) -> StudyResult:
        """Run the study and write ``out_dir/<name>/``: ``comparison.csv``, the figures, ``report.md``."""
        t0 = time.perf_counter()
        folder = Path(out_dir) / self.name
        folder.mkdir(parents=True, exist_ok=True)
        results, params = self.run(progress, folder=folder)
        if progress is not None:
            progress("comparison, figures and report")
        rows = self.compare(results, params)
        write_comparison(folder / "comparison.csv", rows)
        figures = tuple(self.figures(results, folder))
        report = self.report(results, rows, figures)
        write_text(folder / "report.md", to_markdown(report))
        summary = self.summary(results)
        if summary is not None:
            write_json({**summary, "wall time [s]": time.perf_counter() - t0}, folder / "summary.json")
        return StudyResult(self.name, self.title, results, tuple(rows), report, folder, self.quick,
                           self.settings(params), dict(self.causes), time.perf_counter() - t0)

    def extra_columns(self, results, params: ParameterSet | None) -> Mapping[str, Values]:
        """Further comparison columns, title → values by ``(case, metric)``: by default the cases run again
        with each parameter set of :attr:`compare_with`."""
        from .. import params as registry

        out = {}
        for name in self.compare_with:
            other, other_params = self.run(params=registry.load(name))
            out[name] = self.values(other, other_params)
        return out

    def compare(self, results, params: ParameterSet | None) -> list[Row]:
        """Every published number beside its computed value (:func:`h2loop.studies.published.compare`)."""
        return compare(self.published(), self.values(results, params), self.extra_columns(results, params))

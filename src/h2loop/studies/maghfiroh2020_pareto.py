"""The former place of :mod:`h2loop.studies.maghfiroh2020.pareto`, kept so that scripts importing it from here
(``benchmarks/bench_fuzzy.py``) still run; import from the study's package instead."""

from .maghfiroh2020.pareto import Front, front, fuzzy_designs, lqr_designs, pareto_mask, pid_designs, plot_front

__all__ = ["Front", "front", "fuzzy_designs", "lqr_designs", "pareto_mask", "pid_designs", "plot_front"]

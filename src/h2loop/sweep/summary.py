"""Reading a finished sweep: the best designs by a metric, and counts by status."""

from __future__ import annotations

import pandas as pd

from ..core.errors import H2loopError, ParameterError, UnknownNameError
from .dataset import read_results

__all__ = ["best_designs", "metric_columns", "parameter_columns"]


def metric_columns(df: pd.DataFrame) -> list[str]:
    """Names of the metrics recorded (without the ``metric:`` prefix)."""
    return [c.removeprefix("metric:") for c in df.columns if c.startswith("metric:")]


def parameter_columns(df: pd.DataFrame) -> list[str]:
    """Names of the varied parameters recorded."""
    return [c for c in df.columns if not c.startswith(("metric:", "trajectory:")) and c not in
            ("key", "status", "message")]


def best_designs(results, metric: str, n: int = 10, maximize: bool = False, where=None) -> pd.DataFrame:
    """The ``n`` best successful designs by ``metric`` (smallest first unless ``maximize``).

    ``results``: a sweep's output folder, or its results as read by :func:`~h2loop.sweep.read_results`.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError("n", n, "a whole number >= 1")
    df = results if isinstance(results, pd.DataFrame) else read_results(results)
    where = results if where is None and not isinstance(results, pd.DataFrame) else (where or "the results")
    if df.empty:
        raise H2loopError(f"no results in {where}: run `h2loop sweep SWEEP.toml --out {where}` first")
    col = f"metric:{metric}"
    if col not in df.columns:
        raise UnknownNameError("metric", metric, metric_columns(df))
    ok = df[df["status"] == "ok"]
    ok = ok.sort_values(col, ascending=not maximize).head(n)
    return ok[parameter_columns(df) + [col]].rename(columns={col: metric}).reset_index(drop=True)

"""Reading a finished sweep: the best designs by a metric, and counts by status."""

from __future__ import annotations

import pandas as pd

from ..core.errors import H2loopError, UnknownNameError
from .dataset import read_results

__all__ = ["best_designs", "metric_columns"]


def metric_columns(df: pd.DataFrame) -> list[str]:
    """Names of the metrics recorded (without the ``metric:`` prefix)."""
    return [c.removeprefix("metric:") for c in df.columns if c.startswith("metric:")]


def best_designs(out_dir, metric: str, n: int = 10, maximize: bool = False) -> pd.DataFrame:
    """The ``n`` best successful designs by ``metric`` (smallest first unless ``maximize``)."""
    df = read_results(out_dir)
    if df.empty:
        raise H2loopError(f"no results in {out_dir}: run `h2loop sweep SWEEP.toml --out {out_dir}` first")
    col = f"metric:{metric}"
    if col not in df.columns:
        raise UnknownNameError("metric", metric, metric_columns(df))
    ok = df[df["status"] == "ok"]
    ok = ok.sort_values(col, ascending=not maximize).head(n)
    params = [c for c in df.columns if not c.startswith(("metric:", "trajectory:")) and c not in
              ("key", "status", "message")]
    return ok[params + [col]].rename(columns={col: metric}).reset_index(drop=True)

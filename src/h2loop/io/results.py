"""Trajectories and summaries to Parquet, CSV and JSON, each written atomically."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .atomic import atomic_path, write_text

__all__ = ["write_parquet", "write_csv", "write_json", "read_parquet"]


def _arrow_table(traj):
    """The trajectory's columns as an Arrow table, numeric columns wrapped without a copy.

    ``pa.array(ndarray)`` imports pandas to check for pandas objects (~0.4 s, more than a small run's
    simulation); wrapping the buffer of a numeric column does not.
    """
    import pyarrow as pa

    arrays = []
    for v in traj.columns.values():
        a = np.asarray(v)
        if a.ndim == 1 and a.dtype.kind in "fiu":
            a = np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("="))
            arrays.append(pa.Array.from_buffers(pa.from_numpy_dtype(a.dtype), len(a), [None, pa.py_buffer(a)]))
        else:
            arrays.append(pa.array(a))
    return pa.Table.from_arrays(arrays, names=list(traj.columns))


def write_parquet(traj, path) -> Path:
    """Write a single-run trajectory as one Parquet table (one column per signal), the same bytes for the same
    trajectory."""
    import pyarrow.parquet as pq

    table = _arrow_table(traj)
    # the run's numbers only: the wall time (different on every run) belongs in summary.json, so two identical
    # runs write identical files
    meta = {k: str(v) for k, v in traj.meta.items() if not k.startswith("wall time")}
    table = table.replace_schema_metadata({b"h2loop": json.dumps(meta).encode()})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return Path(path)


def read_parquet(path):
    """Read a trajectory Parquet file back as a pandas DataFrame."""
    import pandas as pd

    return pd.read_parquet(path)


def write_csv(traj, path) -> Path:
    """Write a single-run trajectory as CSV with full float64 precision (shortest round-trip digits).

    Arrow's CSV writer: the 12,001 x 30 bicycle trajectory in 0.05 s instead of 1.2 s through pandas.
    """
    import pyarrow.csv as pcsv

    table = _arrow_table(traj)
    with atomic_path(path) as tmp:
        pcsv.write_csv(table, tmp, pcsv.WriteOptions(quoting_style="needed"))
    return Path(path)


def _clean(v):
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    if isinstance(v, np.generic | np.ndarray):
        return _clean(v.tolist())
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def write_json(obj, path) -> Path:
    """Write ``obj`` as indented JSON (numpy values converted, non-finite numbers as null)."""
    return write_text(path, json.dumps(_clean(obj), indent=2) + "\n")

"""The results of a sweep as a Parquet dataset: one file per chunk, written atomically, one row per design.

``DIR/sweep.json`` records the sweep file and its designs; ``DIR/results/part-<hash>.parquet`` holds finished
chunks. A chunk file appears whole or not at all, so an interrupted sweep resumes from the files present.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pandas as pd

from ..io.atomic import atomic_path

__all__ = ["part_path", "write_part", "done_keys", "read_results"]


def part_path(out_dir, keys) -> Path:
    """The file of the chunk made of the designs ``keys``."""
    h = hashlib.sha256("".join(keys).encode()).hexdigest()[:16]
    return Path(out_dir) / "results" / f"part-{h}.parquet"


def write_part(out_dir, rows) -> Path:
    """Write one chunk's rows atomically; return its path."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = part_path(out_dir, [r["key"] for r in rows])
    table = pa.Table.from_pandas(pd.DataFrame(rows), preserve_index=False)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return path


def _parts(out_dir):
    return sorted((Path(out_dir) / "results").glob("part-*.parquet"))


def done_keys(out_dir) -> set[str]:
    """Keys of every design already recorded (whatever its status)."""
    import pyarrow.parquet as pq

    keys = set()
    for p in _parts(out_dir):
        keys.update(pq.read_table(p, columns=["key"]).column("key").to_pylist())
    return keys


def read_results(out_dir) -> pd.DataFrame:
    """All recorded designs as one DataFrame (opens with pandas or pyarrow.dataset alike)."""
    parts = _parts(out_dir)
    if not parts:
        return pd.DataFrame(columns=["key", "status", "message"])
    return pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)

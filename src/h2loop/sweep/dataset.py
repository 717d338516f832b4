"""The results of a sweep as a Parquet dataset: one file per chunk, written atomically, one row per design.

``DIR/sweep.json`` records the sweep file and its designs; ``DIR/results/part-<hash>.parquet`` holds finished
chunks, ``<hash>`` the hash of the chunk's design keys, each part tagged with the sweep's fingerprint. A chunk
file appears whole or not at all, so an interrupted sweep resumes from the files present. A part that cannot be
read (truncated, empty), lacks the columns of a sweep, was written by another sweep, or whose keys do not hash
to its name (a file from elsewhere) is skipped by the readers and set aside in ``DIR/corrupt/`` by the next
sweep run, which recomputes its designs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import sys
from pathlib import Path

import pandas as pd

from ..io.atomic import atomic_path

__all__ = ["part_path", "write_part", "done_keys", "read_results", "load_results", "scan", "set_aside",
           "Results"]


def part_path(out_dir, keys) -> Path:
    """The file of the chunk made of the designs ``keys``."""
    h = hashlib.sha256("".join(keys).encode()).hexdigest()[:16]
    return Path(out_dir) / "results" / f"part-{h}.parquet"


def write_part(out_dir, rows, fingerprint: str = "") -> Path:
    """Write one chunk's rows atomically, tagged with the sweep's ``fingerprint``; return its path."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = part_path(out_dir, [r["key"] for r in rows])
    table = pa.Table.from_pandas(pd.DataFrame(rows), preserve_index=False)
    if fingerprint:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), _TAG: fingerprint.encode()})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return path


_TAG = b"h2loop sweep fingerprint"


def recorded_fingerprint(out_dir) -> str | None:
    """The fingerprint of the sweep that owns ``out_dir`` (from its sweep.json), or None."""
    import json

    try:
        return json.loads((Path(out_dir) / "sweep.json").read_text()).get("fingerprint")
    except (OSError, ValueError, AttributeError):
        return None


def _parts(out_dir):
    return sorted((Path(out_dir) / "results").glob("part-*.parquet"))


def _check_part(path: Path, fingerprint):
    """The part's keys, or the reason it cannot be used."""
    import pyarrow.parquet as pq

    if path.stat().st_size == 0:
        return None, "empty file"
    try:
        table = pq.read_table(path, columns=["key", "status"])
    except Exception as e:  # noqa: BLE001  (pyarrow raises several types for a damaged file)
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        return None, f"not a readable Parquet file of a sweep ({msg[:120]})"
    tag = (table.schema.metadata or {}).get(_TAG)
    if fingerprint and tag is not None and tag.decode() != fingerprint:
        return None, f"written by another sweep (fingerprint {tag.decode()}, this folder's is {fingerprint})"
    keys = table.column("key").to_pylist()
    if not keys or not all(isinstance(k, str) for k in keys) or part_path(path.parent.parent, keys) != path:
        return None, "its designs do not match its name (a file from another folder or sweep)"
    return keys, ""


def scan(out_dir, expected=None):
    """``(good, bad)``: ``[(path, keys)]`` of the usable parts and ``[(path, reason)]`` of the others.

    ``expected``: the design keys of the sweep; a part holding any other key is bad (another sweep's file).
    """
    good, bad = [], []
    fingerprint = recorded_fingerprint(out_dir)
    for p in _parts(out_dir):
        keys, why = _check_part(p, fingerprint)
        if keys is not None and expected is not None and not set(keys) <= expected:
            keys, why = None, "it holds designs that are not of this sweep"
        (good if keys is not None else bad).append((p, keys) if keys is not None else (p, why))
    return good, bad


def set_aside(out_dir, bad) -> list[Path]:
    """Move the ``bad`` parts to ``DIR/corrupt/`` with a warning on stderr; return their new paths."""
    moved = []
    if not bad:
        return moved
    dest = Path(out_dir) / "corrupt"
    dest.mkdir(exist_ok=True)
    for p, why in bad:
        target = dest / p.name
        n = 1
        while target.exists():
            target, n = dest / f"{p.stem}.{n}{p.suffix}", n + 1
        os.replace(p, target)
        moved.append(target)
        print(f"h2loop: warning: {p.parent.name}/{p.name}: {why}; set aside as {dest.name}/{target.name}, "
              "its designs are recomputed", file=sys.stderr)
    return moved


def done_keys(out_dir, expected=None) -> set[str]:
    """Keys of every design recorded in a usable part (whatever its status)."""
    return {k for _, keys in scan(out_dir, expected)[0] for k in keys}


@dataclasses.dataclass(frozen=True)
class Results:
    """The recorded designs (one row each) and the part files skipped, ``[(path, reason)]``."""

    frame: pd.DataFrame
    skipped: list

    def skipped_note(self) -> str:
        """One line saying which parts were skipped, or an empty string."""
        if not self.skipped:
            return ""
        parts = "; ".join(f"{p.name} ({why})" for p, why in self.skipped[:3])
        more = f" and {len(self.skipped) - 3} more" if len(self.skipped) > 3 else ""
        return (f"skipped {len(self.skipped)} damaged part file(s): {parts}{more}; the next `h2loop sweep` run "
                "sets them aside and recomputes their designs")


def load_results(out_dir) -> Results:
    """All designs of the usable parts (each design once), and what was skipped."""
    good, bad = scan(out_dir)
    frames = []
    for p, _ in good:
        try:
            frames.append(pd.read_parquet(p))
        except Exception as e:  # noqa: BLE001  (damage past the key column)
            bad.append((p, f"not a readable Parquet file ({str(e).splitlines()[0][:120] if str(e) else e!r})"))
    if not frames:
        return Results(pd.DataFrame(columns=["key", "status", "message"]), bad)
    df = pd.concat(frames, ignore_index=True).drop_duplicates("key", keep="first").reset_index(drop=True)
    return Results(df, bad)


def read_results(out_dir) -> pd.DataFrame:
    """All recorded designs as one DataFrame (opens with pandas or pyarrow.dataset alike); damaged parts skipped."""
    return load_results(out_dir).frame

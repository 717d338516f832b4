"""Simulation results by signal name.

A :class:`Trajectory` holds the logged samples as numpy arrays keyed by label (``"speed [m/s]"``), the first
column ``"time [s]"``. It converts to pandas and writes Parquet and CSV (through :mod:`h2loop.io`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from .errors import UnknownNameError

__all__ = ["Trajectory"]


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Logged signals of one run (or of a batch: each column then has a leading design axis).

    Parameters
    ----------
    columns : mapping of str to ndarray
        Labels to samples; ``"time [s]"`` first.
    status : ndarray of int
        0 where the run succeeded; otherwise a failure code (see :mod:`h2loop.sim`), one per design.
    meta : mapping
        Free-form facts about the run (solver, tick, parameter set, ...).
    """

    columns: Mapping[str, np.ndarray]
    status: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((), dtype=int))
    meta: Mapping[str, object] = dataclasses.field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        """The logging times [s]."""
        return self.columns["time [s]"]

    @property
    def names(self) -> tuple[str, ...]:
        """All column labels in order."""
        return tuple(self.columns)

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self.columns:
            return self.columns[name]
        for label, col in self.columns.items():  # accept the bare name without its unit
            if label.split(" [")[0] == name:
                return col
        raise UnknownNameError("signal", name, self.columns)

    def __contains__(self, name: str) -> bool:
        try:
            self[name]
        except KeyError:
            return False
        return True

    @property
    def batch_size(self) -> int | None:
        """Number of designs, or ``None`` for a single run."""
        t = self.columns["time [s]"]
        return None if t.ndim == 1 else t.shape[0]

    def design(self, i: int) -> Trajectory:
        """The single-run trajectory of design ``i`` of a batch."""
        if self.batch_size is None:
            raise ValueError("design(i) needs a batched trajectory")
        cols = {k: np.asarray(v[i]) for k, v in self.columns.items()}
        return Trajectory(cols, np.asarray(self.status)[i], dict(self.meta))

    def final(self) -> dict[str, float]:
        """The last logged value of every column (single run)."""
        return {k: float(v[..., -1]) for k, v in self.columns.items()}

    def to_pandas(self):
        """A pandas DataFrame, one column per signal (single run)."""
        import pandas as pd

        if self.batch_size is not None:
            raise ValueError("to_pandas() needs a single run; use design(i) on a batch")
        return pd.DataFrame({k: np.asarray(v) for k, v in self.columns.items()})

"""The opening every study's ``reproduce`` shares: its output folder, its parameter set, its progress callback."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .. import params as registry
from ..core.parameters import ParameterSet

__all__ = ["begin"]


def _silent(message: str) -> None:
    return None


def begin(out_dir, study: str, progress: Callable[[str], None] | None = None):
    """``(out_dir/study created, the parameter set named study, progress or a silent callback)``."""
    out = Path(out_dir) / study
    out.mkdir(parents=True, exist_ok=True)
    ps: ParameterSet = registry.load(study)
    return out, ps, progress or _silent

"""The live progress of ``h2loop reproduce`` and ``h2loop demo``: study, step, elapsed time, time remaining.

rich redraws the line ten times a second, so the elapsed time runs while a step computes. What remains is
estimated from the last run of the same studies in the same mode (the time each step started and the total,
kept in ``timings.json`` beside the compilation cache, ``~/.cache/h2loop``), else from typical times on a
2-core machine; within a study the estimate restarts at each step from that step's share of the last run.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from rich.live import Live
from rich.text import Text

__all__ = ["StudyProgress", "Estimates", "timings_file", "clock"]

TYPICAL_S = {("hung2020", False): 21.0, ("maghfiroh2020", False): 17.0, ("garcia2012", False): 62.0,
             ("hybrid_bicycle", False): 900.0, ("hung2020", True): 20.0, ("maghfiroh2020", True): 25.0,
             ("garcia2012", True): 45.0, ("hybrid_bicycle", True): 33.0,
             ("ethanol_bicycle", False): 3600.0, ("ethanol_bicycle", True): 27.0}
"""Wall time of each study [s] on a 2-core machine, used without history: the modes ``h2loop demo`` runs (the three
papers in full, the two systems quick) as measured there with two studies at a time and an empty compilation
cache; the others typical. Their order decides which study a free worker takes next (the longest first)."""


def timings_file() -> Path | None:
    """``timings.json`` beside the compilation cache (``$H2LOOP_CACHE_DIR/..``), or None when it is off."""
    folder = os.environ.get("H2LOOP_CACHE_DIR", str(Path.home() / ".cache" / "h2loop" / "jax"))
    return None if folder.lower() == "off" else Path(folder).parent / "timings.json"


class Estimates:
    """Per study and mode, the last run's total and the offset at which each step began [s]."""

    def __init__(self, path: Path | None):
        self.path = path
        try:
            self.data = json.loads(path.read_text()) if path is not None and path.is_file() else {}
        except (OSError, ValueError):
            self.data = {}

    @staticmethod
    def _key(study: str, quick: bool) -> str:
        return f"{study}:{'quick' if quick else 'full'}"

    def total(self, study: str, quick: bool) -> float:
        """Expected wall time of ``study`` [s]."""
        got = self.data.get(self._key(study, quick), {}).get("total")
        return float(got) if isinstance(got, int | float) else TYPICAL_S.get((study, quick), 60.0)

    def offset(self, study: str, quick: bool, step: str) -> float | None:
        """When ``step`` began in the last run [s after the study's start], if it was seen."""
        got = self.data.get(self._key(study, quick), {}).get("steps", {}).get(step)
        return float(got) if isinstance(got, int | float) else None

    def record(self, study: str, quick: bool, total: float, steps: dict) -> None:
        """Keep this run's times for the next estimate (best effort: an unwritable cache is no error)."""
        self.data[self._key(study, quick)] = {"total": total, "steps": steps}
        if self.path is None:
            return
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.write_text(json.dumps(self.data, indent=1))
        except OSError:
            pass


def clock(seconds: float) -> str:
    """``seconds`` as ``"42 s"`` or ``"m:ss"``."""
    s = int(round(max(seconds, 0.0)))
    return f"{s // 60}:{s % 60:02d}" if s >= 60 else f"{s} s"


def live_line(console, render) -> Live:
    """A transient line on ``console``, redrawn four times a second by ``render``."""
    return Live(console=console, refresh_per_second=4, transient=True, get_renderable=render)


class LiveLine:
    """A context manager over ``self.live`` (a :func:`live_line`): the line shows while the block runs."""

    def __enter__(self):
        self.live.__enter__()
        return self

    def __exit__(self, *exc):
        return self.live.__exit__(*exc)


class StudyProgress(LiveLine):
    """A live line ``elapsed · ≈ remaining · study: step``, for the studies ``names`` run one after another."""

    def __init__(self, console, names, quick: bool | dict, estimates: Estimates):
        """``quick``: the mode of every study, or ``{study: quick}`` (the main job mixes them)."""
        self.names, self.modes, self.est = list(names), quick, estimates
        self.t_all = self.t_study = self.t_step = time.perf_counter()
        self.study, self.step, self.step_offset, self.steps = None, "starting", None, {}
        self.live = live_line(console, self._render)

    def start(self, study: str) -> None:
        """A new study begins."""
        self.study, self.steps = study, {}
        self.t_study = self.t_step = time.perf_counter()
        self.update("starting")

    def update(self, step: str) -> None:
        """The study reports its next step (the progress callback of ``reproduce``)."""
        now = time.perf_counter()
        self.step, self.t_step = step, now
        self.steps.setdefault(step, now - self.t_study)
        self.step_offset = self.est.offset(self.study, self.quick(self.study), step)

    def finish(self) -> float:
        """The study ended: record its times; return its wall time [s]."""
        wall = time.perf_counter() - self.t_study
        self.est.record(self.study, self.quick(self.study), wall, self.steps)
        return wall

    def remaining(self, now: float | None = None) -> float:
        """Estimated seconds until the last study ends."""
        now = time.perf_counter() if now is None else now
        total = self.est.total(self.study, self.quick(self.study))
        if self.step_offset is not None:  # the last run's rest after this step, minus the time spent in it
            left = total - self.step_offset - (now - self.t_step)
        else:
            left = total - (now - self.t_study)
        later = self.names[self.names.index(self.study) + 1:] if self.study in self.names else []
        return max(left, 0.0) + sum(self.est.total(n, self.quick(n)) for n in later)

    def quick(self, study: str) -> bool:
        """Whether ``study`` runs in its reduced form (before the first study starts, ``study`` is None)."""
        return bool(self.modes.get(study, False) if isinstance(self.modes, dict) else self.modes)

    def _render(self):
        """The line, times first (a narrow terminal cuts the step's name, not the clock)."""
        now = time.perf_counter()
        k = self.names.index(self.study) + 1 if self.study in self.names else 0
        return Text.assemble((f"{clock(now - self.t_all)} elapsed", "green"), "  ",
                             (f"≈ {clock(self.remaining(now))} left", "yellow"), "  ",
                             (f"[{k}/{len(self.names)}] {self.study}", "bold"),
                             f" {clock(now - self.t_study)}: {self.step}", no_wrap=True, overflow="ellipsis")

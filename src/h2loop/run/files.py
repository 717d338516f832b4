"""The result files of ``h2loop run``: ``trajectory.parquet``, ``trajectory.csv``, ``summary.json`` and
``overview.png``, written into a temporary sibling of the output folder, which replaces the folder as a whole
once all four are written (:func:`~h2loop.io.outdir.replace_folder`); nothing is written when validation or
the simulation fails, and a failed write (a full disk) leaves the earlier results as they were.
"""

from __future__ import annotations

from ..core.errors import H2loopError
from ..io.outdir import check_out_dir, replace_folder
from ..io.results import write_csv, write_json, write_parquet

__all__ = ["write_run", "RUN_FILES"]

RUN_FILES = frozenset({"trajectory.parquet", "trajectory.csv", "summary.json", "overview.png"})
"""The files of a run folder: an existing ``--out`` holding only these is replaced by a new run."""


def write_run(out_dir, system, traj, summary) -> dict:
    """Write the four result files as one set replacing ``out_dir``; return their final paths by kind."""
    from ..plot.overview import overview_figure  # matplotlib is imported on use

    out = check_out_dir(out_dir, RUN_FILES)
    try:
        with replace_folder(out) as tmp:
            write_parquet(traj, tmp / "trajectory.parquet")
            write_csv(traj, tmp / "trajectory.csv")
            write_json(summary, tmp / "summary.json")
            overview_figure(traj, system.overview, tmp / "overview.png",
                            title=f"{summary['parameter set']}: {summary['description']}")
    except OSError as e:
        raise H2loopError(f"cannot write the results to {str(out)!r}: {e.strerror or e}; nothing was "
                          "changed there") from None
    return {name: out / name for name in ("trajectory.parquet", "trajectory.csv", "summary.json",
                                          "overview.png")}

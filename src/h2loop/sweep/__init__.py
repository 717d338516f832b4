"""Design sweeps: grids and samples, chunked vmapped runs (local or Dask), a resumable Parquet dataset."""

from .dataset import read_results as read_results
from .driver import SweepReport as SweepReport
from .driver import run_sweep as run_sweep
from .spec import SweepSpec as SweepSpec
from .spec import load_sweep as load_sweep
from .summary import best_designs as best_designs

"""Files in and out: scenario files, results (Parquet, CSV, JSON), atomic writes."""

from .run import run_spec as run_spec
from .run import write_run as write_run
from .scenario_file import ScenarioSpec as ScenarioSpec
from .scenario_file import load_scenario as load_scenario
from .scenario_file import parse_overrides as parse_overrides

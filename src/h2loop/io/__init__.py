"""Files in and out: scenario files, results (Parquet, CSV, JSON), route and table files, atomic writes.

Below :mod:`h2loop.systems` and :mod:`h2loop.plot`: io reads and writes, it runs nothing (a run of a scenario
file is :mod:`h2loop.run`).
"""

from .scenario_file import ScenarioSpec as ScenarioSpec
from .scenario_file import load_scenario as load_scenario
from .scenario_file import parse_overrides as parse_overrides

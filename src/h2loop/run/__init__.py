"""One run of a scenario file, as ``h2loop run`` does it: the file's system and scenario, the simulation, the
result files. Composes :mod:`h2loop.io` (the file), :mod:`h2loop.systems` (what it names), :mod:`h2loop.sim` and
:mod:`h2loop.plot`; sweeps and fits start from :func:`prepare` too.
"""

from .files import RUN_FILES as RUN_FILES
from .files import write_run as write_run
from .scenario import prepare as prepare
from .scenario import run_spec as run_spec

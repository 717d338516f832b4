"""h2loop: simulate hydrogen and fuel-cell energy systems and design their control loops.

Importing h2loop enables float64 in JAX (``jax_enable_x64``): every model runs in double precision.
"""

__version__ = "0.1.0"

import jax as _jax

_jax.config.update("jax_enable_x64", True)

from .core import (  # noqa: E402
    AbstractController as AbstractController,
    AbstractPlant as AbstractPlant,
    H2loopError as H2loopError,
    ParameterError as ParameterError,
    ParameterSet as ParameterSet,
    Scenario as Scenario,
    SolverOptions as SolverOptions,
    Trajectory as Trajectory,
    Variable as Variable,
)
from .sim import batch as batch  # noqa: E402
from .sim import simulate as simulate  # noqa: E402

"""h2loop: simulate hydrogen and fuel-cell energy systems and design their control loops.

Importing h2loop enables float64 in JAX (``jax_enable_x64``): every model runs in double precision.
"""

__version__ = "0.1.0"

import jax as _jax

_jax.config.update("jax_enable_x64", True)

from .core import AbstractController as AbstractController  # noqa: E402
from .core import AbstractPlant as AbstractPlant  # noqa: E402
from .core import H2loopError as H2loopError  # noqa: E402
from .core import ParameterError as ParameterError  # noqa: E402
from .core import ParameterSet as ParameterSet  # noqa: E402
from .core import Scenario as Scenario  # noqa: E402
from .core import SolverOptions as SolverOptions  # noqa: E402
from .core import Trajectory as Trajectory  # noqa: E402
from .core import Variable as Variable  # noqa: E402
from .sim import batch as batch  # noqa: E402
from .sim import simulate as simulate  # noqa: E402

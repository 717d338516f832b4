"""h2loop: simulate hydrogen and fuel-cell energy systems and design their control loops.

Importing h2loop enables float64 in JAX (``jax_enable_x64``): every model runs in double precision. The
public names below are imported on first use, so ``import h2loop`` and ``h2loop --help`` do not pay for
importing JAX; when JAX is not imported yet, float64 is requested through ``JAX_ENABLE_X64``, which JAX reads
when it is imported.
"""

import importlib as _importlib
import os as _os
import sys as _sys

__version__ = "0.1.0"

if "jax" in _sys.modules:
    _sys.modules["jax"].config.update("jax_enable_x64", True)
else:
    _os.environ["JAX_ENABLE_X64"] = "1"

_EXPORTS = {
    "AbstractController": "core", "AbstractPlant": "core", "H2loopError": "core", "ParameterError": "core",
    "ParameterSet": "core", "Scenario": "core", "SolverOptions": "core", "Trajectory": "core",
    "Variable": "core", "batch": "sim", "simulate": "sim", "connect": "core", "Param": "core",
    "fit": "fitting",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(_importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module 'h2loop' has no attribute {name!r}")


def __dir__():
    return sorted([*_EXPORTS, "__version__"])

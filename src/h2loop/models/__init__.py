"""Physical models, one component per file, their equations and references in the docstring.

Imports :mod:`h2loop.core` only. Names are imported on first use.
"""

from ..core.lazy import lazy_exports

_EXPORTS = {
    "LinearPlant": "lti",
    "Bicycle": "bicycle",
    "ConveyorPlant": "conveyor",
    "ReformerPlant": "reformer",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)

"""Analysis of plants and responses: metrics, operating points, linearisation, interaction measures, tuning.

Imports :mod:`h2loop.core` only, never a concrete model. Names are imported on first use (``from
h2loop.analysis import step_metrics`` loads only ``metrics.py``): ``h2loop run`` pays for what it uses.
"""

from ..core.lazy import lazy_exports

# linearize shares its name with the submodule linearize.py: imported eagerly so that importing the
# submodule elsewhere never shadows the function
from .linearize import linearize as linearize  # noqa: E402

_EXPORTS = {
    "FOPDT": "fopdt", "fit_fopdt": "fopdt",
    "condition_number": "interaction", "finite_difference_gains": "interaction", "mri": "interaction",
    "niederlinski": "interaction", "rank_pairings": "interaction", "rga": "interaction",
    "rga_number": "interaction", "scale": "interaction", "singular_values": "interaction",
    "LinearSystem": "linearize", "frequency_response": "linearize", "steady_state_gain": "linearize",
    "change_info": "metrics", "energy": "metrics", "iae": "metrics", "ise": "metrics", "itae": "metrics",
    "step_info": "metrics", "step_metrics": "metrics",
    "OperatingPoint": "operating_point", "find_operating_point": "operating_point",
    "PIDGains": "tuning", "imc": "tuning", "ise_plus_effort": "tuning", "optimize_pi": "tuning",
    "simc": "tuning", "ultimate_gain": "tuning", "ziegler_nichols": "tuning",
    "ziegler_nichols_ultimate": "tuning",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
__all__ = sorted([*__all__, "linearize"])

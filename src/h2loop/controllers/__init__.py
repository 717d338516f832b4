"""Control laws as discrete ``init``/``step`` controllers. Imports :mod:`h2loop.core` only.

Names are imported on first use (``from h2loop.controllers import PID`` loads only ``pid.py``).
"""

from ..core.lazy import lazy_exports

# lqr/dlqr share their names with the submodule lqr.py: imported eagerly so that importing the submodule
# elsewhere never shadows the functions (lqr.py itself imports scipy only when called)
from .lqr import dlqr as dlqr  # noqa: E402
from .lqr import lqr as lqr  # noqa: E402

_EXPORTS = {
    "PID": "pid", "pid_law": "pid", "pid_parameters": "pid",
    "StateFeedback": "state_feedback",
    "FuzzyVariable": "fuzzy", "MamdaniFIS": "fuzzy",
    "FuzzyPID": "fuzzy_pid", "kp_scheduler": "fuzzy_pid",
    "LQRTracking": "lqr",
    "PasPI": "pas_pi",
    "DecentralizedPI": "decentralized", "Loop": "decentralized",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
__all__ = sorted([*__all__, "lqr", "dlqr"])

"""Control laws as discrete ``init``/``step`` controllers. Imports :mod:`h2loop.core` only.

Names are imported on first use (``from h2loop.controllers import PID`` loads only ``pid.py``).
"""

from ..core.lazy import lazy_exports

_EXPORTS = {
    "PID": "pid", "pid_law": "pid",
    "StateFeedback": "state_feedback",
    "FuzzyVariable": "fuzzy", "MamdaniFIS": "fuzzy",
    "FuzzyPID": "fuzzy_pid", "kp_scheduler": "fuzzy_pid",
    "LQRTracking": "lqr", "lqr": "lqr", "dlqr": "lqr",
    "PasPI": "pas_pi",
    "DecentralizedPI": "decentralized", "Loop": "decentralized",
}
__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)

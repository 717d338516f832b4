"""Analysis of plants and responses: metrics, operating points, linearisation, interaction measures, tuning.

Imports :mod:`h2loop.core` only, never a concrete model.
"""

from .metrics import change_info as change_info
from .metrics import energy as energy
from .metrics import iae as iae
from .metrics import ise as ise
from .metrics import itae as itae
from .metrics import step_info as step_info
from .metrics import step_metrics as step_metrics

"""Control laws as discrete ``init``/``step`` controllers. Imports :mod:`h2loop.core` only."""

from .pid import PID as PID
from .pid import pid_law as pid_law
from .state_feedback import StateFeedback as StateFeedback

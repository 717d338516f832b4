"""Control laws as discrete ``init``/``step`` controllers. Imports :mod:`h2loop.core` only."""

from .pid import PID as PID
from .pid import pid_law as pid_law
from .state_feedback import StateFeedback as StateFeedback
from .fuzzy import FuzzyVariable as FuzzyVariable
from .fuzzy import MamdaniFIS as MamdaniFIS
from .fuzzy_pid import FuzzyPID as FuzzyPID
from .fuzzy_pid import kp_scheduler as kp_scheduler
from .lqr import LQRTracking as LQRTracking
from .lqr import dlqr as dlqr
from .lqr import lqr as lqr

"""Analysis of plants and responses: metrics, operating points, linearisation, interaction measures, tuning.

Imports :mod:`h2loop.core` only, never a concrete model.
"""

from .fopdt import FOPDT as FOPDT
from .fopdt import fit_fopdt as fit_fopdt
from .interaction import condition_number as condition_number
from .interaction import finite_difference_gains as finite_difference_gains
from .interaction import mri as mri
from .interaction import niederlinski as niederlinski
from .interaction import rank_pairings as rank_pairings
from .interaction import rga as rga
from .interaction import rga_number as rga_number
from .interaction import scale as scale
from .interaction import singular_values as singular_values
from .linearize import LinearSystem as LinearSystem
from .linearize import frequency_response as frequency_response
from .linearize import linearize as linearize
from .linearize import steady_state_gain as steady_state_gain
from .metrics import change_info as change_info
from .metrics import energy as energy
from .metrics import iae as iae
from .metrics import ise as ise
from .metrics import itae as itae
from .metrics import step_info as step_info
from .metrics import step_metrics as step_metrics
from .operating_point import OperatingPoint as OperatingPoint
from .operating_point import find_operating_point as find_operating_point
from .tuning import PIDGains as PIDGains
from .tuning import imc as imc
from .tuning import ise_plus_effort as ise_plus_effort
from .tuning import optimize_pi as optimize_pi
from .tuning import simc as simc
from .tuning import ultimate_gain as ultimate_gain
from .tuning import ziegler_nichols as ziegler_nichols
from .tuning import ziegler_nichols_ultimate as ziegler_nichols_ultimate

"""The three-stage low-temperature ethanol steam reformer (García et al. 2012; spec ``reformer.md``).

Modules: :mod:`.thermo` (Cp, h, s, ΔH, K), :mod:`.kinetics` (rate laws), :mod:`.balances` (node balances),
:mod:`.layout` (state layouts 285/360), :mod:`.reactor` (the plant), :mod:`.steady_state` (node marching).
"""

from .parameters import PARAMETERS as PARAMETERS
from .parameters import nominal_inputs as nominal_inputs
from .reactor import INPUTS as INPUTS
from .reactor import OUTPUTS as OUTPUTS
from .reactor import ReformerPlant as ReformerPlant
from .steady_state import march as march
from .steady_state import steady_state as steady_state
from .thermo import SPECIES as SPECIES

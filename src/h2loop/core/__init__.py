"""The vocabulary of h2loop: plants, controllers, signals, scenarios, trajectories, parameters, errors.

No physics lives here and nothing else of h2loop is imported.
"""

from .composite import Composite as Composite
from .composite import connect as connect
from .controller import AbstractController as AbstractController
from .controller import read as read
from .declare import Binding as Binding
from .declare import Param as Param
from .errors import H2loopError as H2loopError
from .errors import ParameterError as ParameterError
from .errors import ScenarioError as ScenarioError
from .errors import SimulationError as SimulationError
from .errors import UnknownNameError as UnknownNameError
from .parameters import Parameter as Parameter
from .parameters import ParameterSet as ParameterSet
from .plant import AbstractPlant as AbstractPlant
from .scenario import SOLVERS as SOLVERS
from .scenario import Scenario as Scenario
from .scenario import SolverOptions as SolverOptions
from .signal import AbstractSignal as AbstractSignal
from .signal import Constant as Constant
from .signal import PiecewiseLinear as PiecewiseLinear
from .signal import Ramp as Ramp
from .signal import Step as Step
from .signal import Steps as Steps
from .solver import AbstractSolver as AbstractSolver
from .solver import SolverStatus as SolverStatus
from .trajectory import Trajectory as Trajectory
from .variable import Variable as Variable
from .variable import variables as variables

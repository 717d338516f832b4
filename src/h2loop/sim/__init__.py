"""The simulation engine: the hybrid controller/plant loop, its solvers and batches.

Imports :mod:`h2loop.core` only, never a concrete model.
"""

from .outputs import output_columns as output_columns
from .reduce import Reduced as Reduced
from .reduce import batch_reduce as batch_reduce
from .simulate import batch as batch
from .simulate import simulate as simulate
from .simulate import stack as stack
from .simulate import status_message as status_message

"""The solvers: one per file, all :class:`h2loop.core.AbstractSolver` (``init``/``advance`` over an interval).

=============  =====================================================  ==================
class          method                                                  scenario-file name
=============  =====================================================  ==================
``RK4``        classical Runge-Kutta, fixed step                      ``"rk4"``
``Tsit5``      Tsitouras 5(4), adaptive explicit (diffrax)            ``"tsit5"``
``Dopri5``     Dormand-Prince 5(4), adaptive explicit (diffrax)       ``"dopri5"``
``Kvaerno5``   Kværnø 5(4) ESDIRK, adaptive implicit (diffrax)        ``"kvaerno5"``
``ROS3``       Rosenbrock ROS3, adaptive linearly implicit, block     ``"rosenbrock"``
``ROS34PW2``   Rosenbrock-W, Jacobian kept over steps and ticks       ``"ros34pw2"``
``PlantTicks``  the plant's own tick scheme (``tick_advance``)      ``"cosim"``
``Multirate``  groups of a composite's components, each its own       ``[[simulation.groups]]``
               solver, the other groups' states held (Jacobi)
=============  =====================================================  ==================

A scenario takes a solver object (``Scenario(..., solver=ROS3(rtol=1e-6))``) or, as scenario files do, a
:class:`~h2loop.core.SolverOptions` naming one; :func:`from_options` is the only place where names map to
classes.
"""

from __future__ import annotations

from ...core.scenario import SolverOptions
from ...core.solver import AbstractSolver
from .multirate import Multirate as Multirate
from .plant_ticks import PlantTicks as PlantTicks
from .rk4 import RK4 as RK4
from .ros3 import ROS3 as ROS3
from .rosw import ROS34PW2 as ROS34PW2
from .tableau import ROS3_TABLEAU as ROS3_TABLEAU
from .tableau import ROS34PW2_TABLEAU as ROS34PW2_TABLEAU
from .tableau import RosenbrockTableau as RosenbrockTableau

__all__ = ["RK4", "Tsit5", "Dopri5", "Kvaerno5", "ROS3", "ROS34PW2", "PlantTicks", "Multirate", "RosenbrockTableau",
           "ROS3_TABLEAU", "ROS34PW2_TABLEAU", "from_options", "BY_NAME"]


def _diffrax(name):
    def make(o):
        from . import diffrax_solvers  # diffrax is imported only when one of its solvers is used

        return getattr(diffrax_solvers, name)(o.rtol, o.atol, o.max_steps)

    return make


BY_NAME = {
    "rk4": lambda o: RK4(o.step),
    "tsit5": _diffrax("Tsit5"),
    "dopri5": _diffrax("Dopri5"),
    "kvaerno5": _diffrax("Kvaerno5"),
    "rosenbrock": lambda o: ROS3(o.rtol, o.atol, o.max_steps),
    "ros34pw2": lambda o: ROS34PW2(o.rtol, o.atol, o.max_steps),
    "cosim": lambda o: PlantTicks(),
}
"""Scenario-file solver name → the solver built from :class:`~h2loop.core.SolverOptions`."""


def from_options(solver) -> AbstractSolver:
    """The solver object of a scenario's ``solver`` (a solver object is returned as it is)."""
    if isinstance(solver, AbstractSolver):
        return solver
    if not isinstance(solver, SolverOptions):
        from ...core.errors import H2loopError

        raise H2loopError(f"solver must be an AbstractSolver or SolverOptions, not {type(solver).__name__}")
    main = BY_NAME[solver.method](solver)
    if not solver.groups:
        return main
    return Multirate(tuple((names, BY_NAME[o.method](o)) for names, o in solver.groups), rest=main)


def __getattr__(name):
    if name in ("Tsit5", "Dopri5", "Kvaerno5"):
        from . import diffrax_solvers

        return getattr(diffrax_solvers, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

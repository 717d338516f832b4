"""A runnable system: a plant, its controllers and default schedules, built from a parameter set.

A system module (one per study system, registered in :data:`h2loop.systems.SYSTEMS`) defines
``build(params: ParameterSet) -> System``. Scenario files name a parameter set; the set names its system. The
scenario's ``plant.*`` and ``controller.*`` keys override parameters, its ``signals.*`` replace the system's
default signals by name, and its ``simulation.*`` keys choose duration, solver and logging.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

from ..core.controller import AbstractController
from ..core.declare import Binding
from ..core.plant import AbstractPlant
from ..core.signal import AbstractSignal
from ..core.trajectory import Trajectory

__all__ = ["System"]


@dataclasses.dataclass(frozen=True)
class System:
    """What :func:`h2loop.run.run_spec` needs to simulate a study system.

    Parameters
    ----------
    plant : AbstractPlant
    controllers : tuple of AbstractController
    signals : mapping of str to AbstractSignal
        Default schedules (a scenario file replaces them by name).
    initial_state : mapping of str to float
        Default initial states by name (a scenario's ``initial.*`` overrides them).
    overview : tuple of str
        Column labels plotted in ``overview.png`` (default: the first states and inputs).
    summarize : callable, optional
        ``summarize(trajectory) -> dict`` of scalar metrics written to ``summary.json``.
    postprocess : callable, optional
        ``postprocess(trajectory) -> trajectory`` adding derived columns (e.g. edge units).
    postprocess_batch, summarize_batch : callable, optional
        The same for a whole batch at once, which sweeps use when given:
        ``postprocess_batch(trajectory, plant_params) -> trajectory`` (columns and parameters with a leading
        design axis) and ``summarize_batch(trajectory) -> dict`` of arrays over the designs. Design ``i`` of
        their results must equal ``postprocess`` / ``summarize`` of design ``i`` alone.
    reductions : callable, optional
        ``reductions(duration) -> {metric: (keys, combine)}``: metrics of :attr:`summarize_batch` that are
        functions of running reductions (:func:`h2loop.sim.batch_reduce` keys such as ``("speed [m/s]",
        "max")``), ``combine(*values)`` giving the metric from the keys' values; sweeps that keep only such
        metrics (and ``final/<column>``) compute them inside the loop instead of logging every tick. Each
        must equal :attr:`summarize_batch`'s metric of the same name on the logged samples.
    binding : Binding, optional
        Which parameter-set keys feed which leaves of the plant's and the controllers' ``params`` (from the
        components' declared parameters): a design of those keys is applied to the built system without
        rebuilding it (:meth:`values_for`). Keys not in it are structural (they change what is built).
    """

    plant: AbstractPlant
    controllers: tuple[AbstractController, ...] = ()
    signals: Mapping[str, AbstractSignal] = dataclasses.field(default_factory=dict)
    initial_state: Mapping[str, float] = dataclasses.field(default_factory=dict)
    overview: tuple[str, ...] = ()
    summarize: Callable[[Trajectory], dict] | None = None
    postprocess: Callable[[Trajectory], Trajectory] | None = None
    postprocess_batch: Callable[[Trajectory, object], Trajectory] | None = None
    summarize_batch: Callable[[Trajectory], dict] | None = None
    reductions: Callable[[float], dict] | None = None
    binding: Binding | None = None

    @property
    def trees(self) -> tuple:
        """``(plant.params, controller_0.params, ...)``."""
        return (self.plant.params, *(c.params for c in self.controllers))

    def values_for(self, values: Mapping[str, object]) -> tuple:
        """``(plant_params, controller_params)`` with ``values`` (key → validated number) set, no rebuild.

        Raises
        ------
        H2loopError
            When the system has no binding, or for a key that is not a number of it (a structural key).
        """
        from ..core.errors import H2loopError

        if self.binding is None:
            raise H2loopError(f"system of {type(self.plant).__name__} declares no parameter binding")
        trees = self.binding.apply(self.trees, values)
        return trees[0], tuple(trees[1:])

"""The fuel-cell + battery hybrid bicycle of parameter set ``hung2020_hybrid`` (reference spec hybrid.md).

``build(params)`` connects the seven components of :mod:`h2loop.models.hybrid` and three controllers, stepped
in this order every tick (hybrid.md §1): the route (:class:`~h2loop.controllers.route.RouteSchedule`, grade at
the measured distance), the energy manager (:class:`~h2loop.controllers.ems.EnergyManager` with the strategy
``controller.ems.kind``, every ``controller.ems.sample_time``) and the motor controller
(:class:`~h2loop.controllers.pas_bus.PasBus`). Every key is bound (:meth:`System.values_for`), the stack's
parameters both into the plant and into the energy manager's copy of the polarisation.

A scenario may give ``[signals."speed reference"]`` (any kind, e.g. ``table``) instead of the constant
``controller.speed_reference``. ``postprocess`` adds every component output and ``motor shaft power [W]`` =
``(K_b i_a⁺ − B_1 ω) ω``; the summary (:mod:`.hybrid_metrics`) is over the ticks up to the finish tick, the
first with ``x_n ≥ L`` (the trajectory itself runs to ``simulation.duration``, t_max).
"""

from __future__ import annotations

import jax
import numpy as np

from ..controllers.ems import EMS_PARAMETERS, EnergyManager
from ..controllers.ems_ecms import Ecms
from ..controllers.ems_follower import Follower
from ..controllers.ems_fuzzy import FuzzyEms
from ..controllers.ems_thermostat import Thermostat
from ..controllers.fuzzy import MamdaniFIS
from ..controllers.pas_bus import PasBus
from ..controllers.route import RouteSchedule
from ..core.declare import Binding, bind, make
from ..core.signal import Constant
from ..core.trajectory import Trajectory
from ..io.route_file import reference_route
from ..models import pem_stack
from ..models.hybrid import COMPONENTS, hybrid_bicycle
from ..models.stack import STACK_PARAMETERS
from ..sim.outputs import output_columns
from .base import System
from .hybrid_metrics import Rating, metrics

__all__ = ["build", "binding", "strategy", "with_outputs", "finish", "summarize", "OVERVIEW", "FIS_FILE"]

DISTANCE_SIGNALS = ("grade", "speed reference", "wind speed")
"""Signals a scenario may give by distance (a user's route replacing ``controller.route``; the speed reference
and the head wind along the route)."""

OVERVIEW = ("speed [m/s]", "distance [m]", "grade [-]", "battery SOC [-]", "bus voltage [V]", "stack power [W]",
            "battery power [W]", "motor power [W]", "hydrogen used [mol]")
FIS_FILE = "hybrid_ems.fis"
"""The fuzzy energy manager's rule base, shipped with the parameter sets."""


def strategy(kind: str, params=None):
    """The strategy object of ``controller.ems.kind``."""
    if kind == "thermostat":
        return Thermostat()
    if kind == "follower":
        return Follower()
    if kind == "fuzzy":
        from .. import params as registry

        return FuzzyEms(MamdaniFIS.from_fis(registry.path(FIS_FILE)))
    if kind == "ecms":
        grid = int(params["controller.ems.grid"]) if params is not None else 100
        return Ecms(grid=grid, cell_voltage=pem_stack.cell_voltage_rhs)
    from ..core.errors import ParameterError

    raise ParameterError("controller.ems.kind", kind, "one of 'thermostat', 'follower', 'fuzzy', 'ecms'")


def binding() -> Binding:
    """Keys → leaves of the plant (tree 0), route (1), energy manager (2) and motor controller (3)."""
    parts = [(0, (name,), prefix, cls.parameters) for name, (cls, prefix) in COMPONENTS.items()]
    return Binding.of(parts + [(2, (), "controller", EMS_PARAMETERS), (2, ("stack",), "plant.stack", STACK_PARAMETERS),
                               (3, (), "controller", PasBus.parameters)])


def _route(params, distance_signals, ts: float) -> RouteSchedule:
    """The route schedule: ``controller.route`` (``controller.route_laps`` times) or the user's ``grade`` by
    distance, with the ``speed reference`` and ``wind speed`` by distance merged into its rows."""
    laps = int(params["controller.route_laps"])
    signals = distance_signals or {}
    user = signals.get("grade")
    if user is None:
        route = reference_route(params["controller.route"], laps)
        x, grade, v_ref, wind = route.distance, route.grade, None, None
    else:
        x, grade, v_ref, wind = user.arrays(laps)
    if signals.get("speed reference") is not None:
        from ..io.route_signal import with_speed

        x, grade, v_ref, wind = with_speed(x, grade, v_ref, wind, signals["speed reference"])
    if signals.get("wind speed") is not None:
        from ..io.route_signal import with_wind

        x, grade, v_ref, wind = with_wind(x, grade, v_ref, wind, signals["wind speed"])
    wind = np.zeros(np.shape(x)) if wind is None else wind  # the plant's wind speed input: 0 unless given
    return RouteSchedule(x, grade, speed_reference=v_ref, sample_time=ts, wind=wind)


def build(params, distance_signals=None) -> System:
    """The hybrid bicycle on the route ``controller.route`` (``controller.route_laps`` times), or on the user's
    route of a scenario's ``grade`` signal by distance (``distance_signals["grade"]``, io/route_signal.py); a
    ``speed reference`` or ``wind speed`` by distance is merged into the route's rows."""
    plant = hybrid_bicycle(params)
    ts = float(params["controller.sample_time"])
    rs = _route(params, distance_signals, ts)
    ems_params = bind(EMS_PARAMETERS, params, "controller")
    ems_params["stack"] = dict(plant.components["stack"].params)
    ems = EnergyManager(ems_params, strategy(params["controller.ems.kind"], params), pem_stack.cell_voltage_rhs,
                        sample_time=float(params["controller.ems.sample_time"]))
    pas = make(PasBus, params, "controller", sample_time=ts, mode=params["controller.pas.mode"])
    length = rs.length

    options = {"ts": ts, "te": ems.sample_time, "ramp_limit": float(params["controller.ems.ramp_up"]),
               "v_ref": float(params["controller.speed_reference"]), "rating": Rating.of(params)}

    def summary(traj, plant_params=None):
        return summarize(traj, plant.params if plant_params is None else plant_params, length, **options)

    def summary_batch(traj):
        """Design by design with each design's plant parameters; NaN rows for failed designs."""
        pp, ok = traj.meta["plant params"], np.asarray(traj.status) == 0
        rows = {i: summary(traj.design(i), _design(pp, i)) for i in np.nonzero(ok)[0]}
        keys = next(iter(rows.values())).keys() if rows else ()
        return {k: np.asarray([rows[i][k] if i in rows else np.nan for i in range(ok.size)], dtype=float)
                for k in keys}

    signals = {"speed reference": Constant(float("nan"))}  # NaN: the controller.speed_reference key holds
    return System(plant, (rs, ems, pas), signals, overview=OVERVIEW, summarize=summary,
                  postprocess=lambda traj: with_outputs(traj, plant),
                  postprocess_batch=lambda traj, pp: _outputs_batch(traj, plant, pp),
                  summarize_batch=summary_batch, binding=binding())


def _outputs_batch(traj: Trajectory, plant, pp) -> Trajectory:
    """:func:`with_outputs` design by design (the battery's tables are per-design leaves), the batch carrying
    its designs' plant parameters (``meta["plant params"]``) for the batch summary."""
    parts = [with_outputs(traj.design(i), plant, _design(pp, i)).columns for i in range(int(np.shape(traj.status)[0]))]
    cols = {k: np.stack([c[k] for c in parts]) for k in parts[0]}
    return Trajectory(cols, traj.status, dict(traj.meta, **{"plant params": pp}))


def _design(pp, i: int):
    """Design ``i``'s plant parameters from the batched ones (every leaf has the leading design axis)."""
    return jax.tree_util.tree_map(lambda a: np.asarray(a)[i], pp)


def with_outputs(traj: Trajectory, plant, params=None) -> Trajectory:
    """``traj`` with every component output and the motor shaft power added."""
    cols = dict(traj.columns)
    for label, col in output_columns(plant, cols, params).items():
        cols.setdefault(label, col)
    cols["motor shaft power [W]"] = (cols["electromagnetic torque [N m]"] - cols["friction torque [N m]"]) * \
        cols["wheel speed [rad/s]"]
    return Trajectory(cols, traj.status, dict(traj.meta))


def finish(cols, length: float) -> dict:
    """The columns cut at the finish tick, the first sample with ``x_n ≥ L`` (all of them if none)."""
    done = np.nonzero(np.asarray(cols["distance [m]"]) >= length)[0]
    return cols if not done.size else {k: np.asarray(v)[: done[0] + 1] for k, v in cols.items()}


def summarize(traj, plant_params, length: float, **options) -> dict:
    """:func:`~h2loop.systems.hybrid_metrics.metrics` of one run as plain numbers (``options`` as there)."""
    return {k: (float(v) if not isinstance(v, bool | str) else v)
            for k, v in metrics(finish(traj.columns, length), plant_params, length, **options).items()}

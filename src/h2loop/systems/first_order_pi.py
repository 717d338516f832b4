"""First-order lag ``tau dy/dt = -y + K (u + d)`` under a sampled PI loop (parameter set
``textbook_first_order``): the smallest runnable system, used by the tutorial and the engine tests.

The plant (:class:`~h2loop.models.first_order.FirstOrderLag`) reads ``plant.gain`` and
``plant.time_constant``; the PI (:class:`~h2loop.controllers.pid.PID`) reads ``controller.kp``, ``ki``,
``u_min``, ``u_max``. The plant's keys and the gains are bound: a sweep applies a design of them without
rebuilding (the limits are built per design: ``u_min < u_max`` is checked then).
"""

from __future__ import annotations

from ..controllers.pid import PID, pid_parameters
from ..core.declare import Binding, bind
from ..core.errors import ParameterError
from ..core.signal import Constant, Step
from ..models.first_order import FirstOrderLag
from .base import System

PI_PARAMETERS = tuple(q for q in pid_parameters() if q.name in ("kp", "ki", "u_min", "u_max"))
"""What the PI reads under ``controller.`` (no derivative action in this set)."""


def build(params) -> System:
    """The plant, the PI loop (output -> control input) and a unit set-point step at t = 1 s."""
    lo, hi = params["controller.u_min"], params["controller.u_max"]
    if not lo < hi:
        raise ParameterError("controller.u_min", lo, f"below controller.u_max = {hi:g}")
    plant = FirstOrderLag(bind(FirstOrderLag.parameters, params, "plant"))
    pi = PID("output", "reference", "control input", params["controller.sample_time"],
             **bind(PI_PARAMETERS, params, "controller"))
    signals = {"reference": Step(1.0, 0.0, 1.0), "disturbance": Constant(0.0)}
    gains = [q for q in PI_PARAMETERS if q.name in ("kp", "ki")]
    binding = Binding.of([(0, (), "plant", FirstOrderLag.parameters), (1, (), "controller", gains)])
    return System(plant, (pi,), signals, overview=("output [-]", "control input [-]", "reference [-]"),
                  summarize=_summary, binding=binding)


def _summary(traj):
    from ..analysis.metrics import step_metrics

    return step_metrics(traj.t, traj["output [-]"], traj["reference [-]"], traj["control input [-]"])

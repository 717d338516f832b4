"""First-order lag ``tau dy/dt = -y + K (u + d)`` under a sampled PI loop (parameter set
``textbook_first_order``): the smallest runnable system, used by the tutorial and the engine tests.
"""

from __future__ import annotations

from ..controllers.pid import PID
from ..core.errors import ParameterError
from ..core.signal import Constant, Step
from ..models.lti import LinearPlant
from .base import System


def build(params) -> System:
    """The plant, the PI loop (output -> control input) and a unit set-point step at t = 1 s."""
    K, tau = params["plant.gain"], params["plant.time_constant"]
    lo, hi = params["controller.u_min"], params["controller.u_max"]
    if not lo < hi:
        raise ParameterError("controller.u_min", lo, f"below controller.u_max = {hi:g}")
    plant = LinearPlant([[-1.0 / tau]], [[K / tau, K / tau]], [[1.0]],
                        states=[("output", "-")], inputs=[("control input", "-"), ("disturbance", "-")],
                        outputs=[("measured output", "-")])
    pi = PID("output", "reference", "control input", params["controller.sample_time"],
             kp=params["controller.kp"], ki=params["controller.ki"], u_min=lo, u_max=hi)
    signals = {"reference": Step(1.0, 0.0, 1.0), "disturbance": Constant(0.0)}
    return System(plant, (pi,), signals, overview=("output [-]", "control input [-]", "reference [-]"),
                  summarize=_summary)


def _summary(traj):
    from ..analysis.metrics import step_metrics

    return step_metrics(traj.t, traj["output [-]"], traj["reference [-]"], traj["control input [-]"])

"""Seed 001's mini conveyor (parameter set ``maghfiroh2020``) under PID, LQR or hybrid fuzzy-PID speed
control.

``controller.type`` picks the controller: ``"pid"`` (parallel PID, Kp = 0.3, Ki = 0.386, Kd = 0.042),
``"lqr"`` (``u = N_r r - K [y_k, y_{k-1}]`` with K = [1.97 0.14] on eq. (1)'s states and the feed-forward gain
N_r of eq. (1), optional integral action) or ``"fuzzy_pid"`` (ideal PID whose Kp the shipped FIS
``maghfiroh2020_kp.fis`` sets from error and power). All sample at ``controller.sample_time`` and drive the
motor
voltage within ``[controller.u_min, controller.u_max]``. Signals: ``speed reference [rpm]`` and ``load mass``
(kg on the belt).
"""

from __future__ import annotations

from ..analysis.metrics import energy, iae, ise, itae, step_info
from ..controllers.fuzzy import MamdaniFIS
from ..controllers.fuzzy_pid import FuzzyPID
from ..controllers.lqr import LQRTracking, tracking_gain
from ..controllers.pid import PID, pid_parameters
from ..core.declare import Binding, bind
from ..core.errors import ParameterError
from ..core.signal import Constant
from ..core.variable import Variable
from ..models.conveyor import CONVEYOR_PARAMETERS, IDENTIFIED_A, IDENTIFIED_B, IDENTIFIED_C, CalibratedConveyor
from ..params import path as param_path
from .base import System

REFERENCE = "speed reference [rpm]"
CONTROLLERS = ("pid", "lqr", "fuzzy_pid")


LIMITS = ("u_min", "u_max")
"""Read under ``controller.`` by every controller kind; the rest under ``controller.<kind>.``."""
PREFIX = {"pid": "controller.pid", "lqr": "controller.lqr", "fuzzy_pid": "controller.fuzzy"}
BOUND_PLANT_KEYS = ("identified.dominant_pole", "drum_radius", "belt_friction")
"""Plant keys a sweep applies to the built plant: their ranges in the set are their whole validity. The motor
keys need the motor-constant check of :class:`CalibratedConveyor` and are built per design."""


def plant_from(params) -> CalibratedConveyor:
    """The electro-mechanical plant calibrated to eq. (1) at the sample time (``models/conveyor.py``)."""
    return CalibratedConveyor(bind(CONVEYOR_PARAMETERS, params, "plant"), params["controller.sample_time"])


def _split(decl, kind):
    """The controller's declaration as ``(prefix, params)`` groups: limits under ``controller.``."""
    return [("controller", [q for q in decl if q.name in LIMITS]),
            (PREFIX[kind], [q for q in decl if q.name not in LIMITS])]


def _values(params, decl, kind) -> dict:
    out = {}
    for prefix, group in _split(decl, kind):
        out |= bind([q for q in group if q.full_key(prefix) in params.parameters], params, prefix)
    return out


def controller_from(params, kind=None):
    """The speed controller named by ``controller.type`` (or ``kind``), bound from its declared keys."""
    kind = params["controller.type"] if kind is None else kind
    if kind not in CONTROLLERS:
        raise ParameterError("controller.type", kind, "one of " + ", ".join(CONTROLLERS))
    ts = params["controller.sample_time"]
    lo, hi = params["controller.u_min"], params["controller.u_max"]
    if not lo < hi:
        raise ParameterError("controller.u_min", lo, f"below controller.u_max = {hi:g}")
    out = Variable("voltage", "V")
    if kind == "pid":
        v = _values(params, pid_parameters("V", "rpm"), kind)
        return PID("speed", REFERENCE, out, ts, measurement_unit="rpm", **v)
    if kind == "lqr":
        K = [params["controller.lqr.k1"], params["controller.lqr.k2"]]
        nr = tracking_gain(IDENTIFIED_A, IDENTIFIED_B, IDENTIFIED_C, K, discrete=True)
        v = _values(params, LQRTracking(K, ["speed", "speed@prev"], "speed", REFERENCE, out, ts,
                                        measurement_unit="rpm").parameters, kind)
        return LQRTracking(K, ["speed", "speed@prev"], "speed", REFERENCE, out, ts, nr=nr, measurement_unit="rpm",
                           **v)
    fis = MamdaniFIS.from_fis(param_path("maghfiroh2020_kp.fis"))
    decl = FuzzyPID("speed", REFERENCE, "electrical power", out, ts, fis, measurement_unit="rpm").parameters
    return FuzzyPID("speed", REFERENCE, "electrical power", out, ts, fis, measurement_unit="rpm",
                    **_values(params, decl, kind))


def binding(params, plant, ctrl) -> Binding:
    """The declared keys a sweep applies without rebuilding: :data:`BOUND_PLANT_KEYS` and the controller's
    gains in the set. Not the limits (``u_min < u_max`` is checked when built), nor the LQR's K (its
    feed-forward N_r follows from it)."""
    plant_part = [q for q in plant.parameters if q.name in BOUND_PLANT_KEYS]
    prefix = PREFIX[params["controller.type"]]
    gains = [q for q in ctrl.parameters if q.name not in LIMITS and q.full_key(prefix) in params.parameters]
    return Binding.of([(0, (), "plant", plant_part), (1, (), prefix, gains)])


def build(params) -> System:
    """Plant, the chosen controller and a 100 rpm no-load set point."""
    signals = {REFERENCE: Constant(100.0), "load mass": Constant(0.0)}
    plant, ctrl = plant_from(params), controller_from(params)
    return System(plant, (ctrl,), signals,
                  overview=("speed [rpm]", REFERENCE, "voltage [V]", "electrical power [W]", "energy [J]"),
                  summarize=summarize, binding=binding(params, plant, ctrl))


def summarize(traj) -> dict:
    """Energy [J] (the plant's energy state, regeneration credited), the energy without crediting regeneration
    (``∫ u i⁺ dt``, the ``energy without regeneration`` state), ISE/IAE/ITAE of the speed error [rpm² s, rpm s,
    rpm s²], and ``step_info`` (python-control names) of the speed against the final set point."""
    t, y, r = traj.t, traj["speed [rpm]"], traj[REFERENCE]
    e = r - y
    e_plus = traj["energy without regeneration [J]"]
    out = {"Energy": float(traj["energy [J]"][-1] - traj["energy [J]"][0]),
           "Energy without regeneration": float(e_plus[-1] - e_plus[0]), "ISE": ise(t, e),
           "IAE": iae(t, e), "ITAE": itae(t, e),
           "Energy (trapezoid of u i)": energy(t, traj["electrical power [W]"])}
    out.update(step_info(t, y, yfinal=float(r[-1])))
    return out

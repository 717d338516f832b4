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

import numpy as np

from ..analysis.metrics import energy, iae, ise, itae, step_info
from ..controllers.fuzzy import MamdaniFIS
from ..controllers.fuzzy_pid import FuzzyPID
from ..controllers.lqr import LQRTracking, tracking_gain
from ..controllers.pid import PID
from ..core.errors import ParameterError
from ..core.signal import Constant
from ..core.variable import Variable
from ..models.conveyor import IDENTIFIED_A, IDENTIFIED_B, IDENTIFIED_C, ConveyorPlant, motor_constants
from ..params import path as param_path
from .base import System

REFERENCE = "speed reference [rpm]"
CONTROLLERS = ("pid", "lqr", "fuzzy_pid")


def plant_from(params) -> ConveyorPlant:
    """The electro-mechanical plant calibrated to eq. (1) at the sample time (``models/conveyor.py``)."""
    ts = params["controller.sample_time"]
    tau = -ts / np.log(params["plant.identified.dominant_pole"])
    R, k, b, J = motor_constants(params["plant.identified.dc_gain"], tau, params["plant.motor.stall_current"],
                                 params["plant.motor.voltage"], params["plant.motor.no_load_current"])
    return ConveyorPlant(R, k, b, J, drum_radius=params["plant.drum_radius"],
                         belt_friction=params["plant.belt_friction"], v_min=0.0,
                         v_max=params["plant.motor.voltage"])


def controller_from(params, kind=None):
    """The speed controller named by ``controller.type`` (or ``kind``)."""
    kind = params["controller.type"] if kind is None else kind
    if kind not in CONTROLLERS:
        raise ParameterError("controller.type", kind, "one of " + ", ".join(CONTROLLERS))
    ts = params["controller.sample_time"]
    lo, hi = params["controller.u_min"], params["controller.u_max"]
    if not lo < hi:
        raise ParameterError("controller.u_min", lo, f"below controller.u_max = {hi:g}")
    out = Variable("voltage", "V")
    if kind == "pid":
        return PID("speed", REFERENCE, out, ts, kp=params["controller.pid.kp"],
                   ki=params["controller.pid.ki"], kd=params["controller.pid.kd"],
                   tf=params["controller.pid.tf"], u_min=lo, u_max=hi)
    if kind == "lqr":
        K = [params["controller.lqr.k1"], params["controller.lqr.k2"]]
        nr = tracking_gain(IDENTIFIED_A, IDENTIFIED_B, IDENTIFIED_C, K, discrete=True)
        return LQRTracking(K, ["speed", "speed@prev"], "speed", REFERENCE, out, ts, nr=nr,
                           ki=params["controller.lqr.ki"], u_min=lo, u_max=hi)
    fis = MamdaniFIS.from_fis(param_path("maghfiroh2020_kp.fis"))
    return FuzzyPID("speed", REFERENCE, "electrical power", out, ts, fis,
                    kp_min=params["controller.fuzzy.kp_min"], kp_max=params["controller.fuzzy.kp_max"],
                    ki=params["controller.fuzzy.ki"], kd=params["controller.fuzzy.kd"],
                    e_scale=params["controller.fuzzy.e_scale"], p_scale=params["controller.fuzzy.p_scale"],
                    u_min=lo, u_max=hi)


def build(params) -> System:
    """Plant, the chosen controller and a 100 rpm no-load set point."""
    signals = {REFERENCE: Constant(100.0), "load mass": Constant(0.0)}
    return System(plant_from(params), (controller_from(params),), signals,
                  overview=("speed [rpm]", REFERENCE, "voltage [V]", "electrical power [W]", "energy [J]"),
                  summarize=summarize)


def summarize(traj) -> dict:
    """Energy [J] (the plant's energy state), ISE/IAE/ITAE of the speed error [rpm² s, rpm s, rpm s²], and
    ``step_info`` (python-control names) of the speed against the final set point."""
    t, y, r = traj.t, traj["speed [rpm]"], traj[REFERENCE]
    e = r - y
    out = {"Energy": float(traj["energy [J]"][-1] - traj["energy [J]"][0]), "ISE": ise(t, e),
           "IAE": iae(t, e), "ITAE": itae(t, e),
           "Energy (trapezoid of u i)": energy(t, traj["electrical power [W]"])}
    out.update(step_info(t, y, yfinal=float(r[-1])))
    return out

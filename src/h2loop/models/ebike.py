"""The fuel-cell pedal-assist bicycle of Hung & Lim (2020) as four connected components.

``stack`` (:class:`~h2loop.models.stack.PemStack`) → ``converter``
(:class:`~h2loop.models.dc_dc.DcDcConverter`) → ``motor`` (:class:`~h2loop.models.hub_motor.HubMotor`) →
``bike`` (:class:`~h2loop.models.bicycle.Bicycle`, with the rider)::

    converter.stack current  → stack.current          stack.voltage           → converter.stack voltage
    motor.armature current   → converter.motor current converter.armature voltage → motor.armature voltage
    bike.wheel speed         → motor.angular speed     bike.angular acceleration → motor.angular acceleration
    motor.electromagnetic torque → bike.electromagnetic torque
    motor.friction torque    → bike.friction torque

The composite's free inputs are ``converter ratio`` (the PAS/PI controller's command) and ``grade`` (the road);
its states and outputs keep the names of the paper's single model (``speed``, ``armature current``, ``stack
voltage``, ...), so trajectories read as before the split.
"""

from __future__ import annotations

from ..core.composite import Composite, connect
from ..core.declare import make
from .bicycle import Bicycle
from .dc_dc import DcDcConverter
from .hub_motor import HubMotor
from .stack import PemStack

__all__ = ["COMPONENTS", "CONNECTIONS", "NAMES", "LEAN", "ebike"]

COMPONENTS = {"bike": (Bicycle, "plant"), "motor": (HubMotor, "plant.motor"),
              "converter": (DcDcConverter, "plant.converter"), "stack": (PemStack, "plant.stack")}
"""Component name → (class, prefix of its keys in the parameter set)."""

CONNECTIONS = (
    ("converter.stack current", "stack.current"), ("stack.voltage", "converter.stack voltage"),
    ("motor.armature current", "converter.motor current"), ("converter.armature voltage", "motor.armature voltage"),
    ("bike.wheel speed", "motor.angular speed"), ("bike.angular acceleration", "motor.angular acceleration"),
    ("motor.electromagnetic torque", "bike.electromagnetic torque"),
    ("motor.friction torque", "bike.friction torque"),
)

NAMES = {
    "bike.distance": "distance", "bike.speed": "speed", "bike.crank angle": "crank angle",
    "motor.armature current": "armature current", "stack.energy": "stack energy",
    "stack.hydrogen used": "hydrogen used", "converter.ratio": "converter ratio", "bike.grade": "grade",
    "stack.voltage": "stack voltage", "converter.stack current": "stack current", "stack.power": "stack power",
    "bike.propulsion force": "propulsion force", "converter.armature voltage": "armature voltage",
    "motor.motor torque": "motor torque", "bike.rider torque": "rider torque", "bike.crank torque": "crank torque",
    "stack.cell voltage": "cell voltage", "stack.current density": "current density",
    "stack.efficiency": "stack efficiency", "stack.hydrogen consumption": "hydrogen consumption",
    "stack.hydrogen flow": "hydrogen flow", "stack.air flow": "air flow", "bike.acceleration": "acceleration",
    "bike.slope force": "slope force", "bike.wind force": "wind force", "bike.rolling force": "rolling force",
    "bike.wheel speed": "wheel speed", "bike.angular acceleration": "angular acceleration",
    "motor.electromagnetic torque": "electromagnetic torque", "motor.friction torque": "friction torque",
}

LEAN = ("stack voltage",)
"""The only output the engine logs (the controller's measurement); the others are evaluated on the logged
samples afterwards (:func:`h2loop.sim.output_columns`), the same numbers at a fraction of the cost."""


def ebike(values, logged=LEAN) -> Composite:
    """The connected e-bike from a parameter set (or a mapping of keys) with the ``plant.*`` keys of hung2020."""
    parts = {name: make(cls, values, prefix) for name, (cls, prefix) in COMPONENTS.items()}
    return connect(parts, CONNECTIONS, names=NAMES, logged=logged)

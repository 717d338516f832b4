"""The fuel-cell + battery hybrid bicycle as seven connected components (reference spec hybrid.md §1, §3).

Stack → stack converter (``fcc``, current-controlled, η_fc) → DC bus ← battery (directly on the bus) → motor
drive (``drive``, the e-bike's one-quadrant chopper with ratio d, η_md) → hub motor → bicycle with rider::

    fcc.stack current → stack.current        stack.voltage → fcc.stack voltage
    fcc.output power  → bus.source power     drive.stack current → bus.drive current
    battery.electromotive force → bus.electromotive force
    battery.series resistance   → bus.series resistance
    bus.battery current → battery.current    bus.voltage → drive.stack voltage
    motor.armature current → drive.motor current   drive.armature voltage → motor.armature voltage
    bike.wheel speed → motor.angular speed   bike.angular acceleration → motor.angular acceleration
    motor.electromagnetic torque → bike.electromagnetic torque   motor.friction torque → bike.friction torque

Free inputs: ``converter ratio`` (PAS/PI), ``stack current command`` (energy manager), ``grade`` and
``wind speed`` (the road: the route, hybrid.md §6.1; the wind is a signal, 0 unless the route gives it).
The drive is :class:`~h2loop.models.dc_dc.DcDcConverter` with its "stack" side on the bus: its ``stack current``
is the bus current ``I_md = d i_a⁺/η_md`` of the motor drive (public name ``drive current``).
"""

from __future__ import annotations

from ..core.composite import Composite, connect
from ..core.declare import make
from .battery import Battery
from .bicycle import Bicycle
from .dc_bus import DcBus
from .dc_dc import DcDcConverter
from .fc_converter import FcConverter
from .hub_motor import HubMotor
from .stack import PemStack

__all__ = ["COMPONENTS", "CONNECTIONS", "NAMES", "LOGGED", "hybrid_bicycle"]

COMPONENTS = {"bike": (Bicycle, "plant"), "motor": (HubMotor, "plant.motor"),
              "drive": (DcDcConverter, "plant.converter"), "stack": (PemStack, "plant.stack"),
              "fcc": (FcConverter, "plant.fc_converter"), "battery": (Battery, "plant.battery"),
              "bus": (DcBus, "plant.bus")}
"""Component name → (class, prefix of its keys in the parameter set)."""

CONNECTIONS = (
    ("fcc.stack current", "stack.current"), ("stack.voltage", "fcc.stack voltage"),
    ("fcc.output power", "bus.source power"), ("drive.stack current", "bus.drive current"),
    ("battery.electromotive force", "bus.electromotive force"),
    ("battery.series resistance", "bus.series resistance"),
    ("bus.battery current", "battery.current"), ("bus.voltage", "drive.stack voltage"),
    ("motor.armature current", "drive.motor current"), ("drive.armature voltage", "motor.armature voltage"),
    ("bike.wheel speed", "motor.angular speed"), ("bike.angular acceleration", "motor.angular acceleration"),
    ("motor.electromagnetic torque", "bike.electromagnetic torque"),
    ("motor.friction torque", "bike.friction torque"),
)

NAMES = {
    "bike.distance": "distance", "bike.speed": "speed", "bike.crank angle": "crank angle",
    "motor.armature current": "armature current", "stack.energy": "stack energy",
    "stack.hydrogen used": "hydrogen used", "battery.SOC": "battery SOC", "battery.RC voltage": "battery RC voltage",
    "battery.energy": "battery energy", "battery.chemical energy": "battery chemical energy",
    "battery.loss energy": "battery loss energy", "battery.throughput": "battery throughput",
    "bus.drive energy": "motor energy",
    "drive.ratio": "converter ratio", "fcc.current command": "stack current command", "bike.grade": "grade",
    "bike.wind speed": "wind speed",
    "bus.voltage": "bus voltage", "bus.battery current": "battery current", "bus.battery power": "battery power",
    "bus.drive power": "motor power", "drive.stack current": "drive current", "battery.OCV": "battery OCV",
    "battery.electromotive force": "battery electromotive force",
    "battery.series resistance": "battery series resistance", "battery.terminal voltage": "battery voltage",
    "battery.power": "battery terminal power", "fcc.stack current": "stack current",
    "fcc.output power": "stack converter power", "stack.voltage": "stack voltage", "stack.power": "stack power",
    "drive.armature voltage": "armature voltage", "stack.efficiency": "stack efficiency",
    "stack.cell voltage": "cell voltage", "stack.current density": "current density",
    "stack.hydrogen consumption": "hydrogen consumption", "stack.hydrogen flow": "hydrogen flow",
    "stack.air flow": "air flow", "bike.propulsion force": "propulsion force", "motor.motor torque": "motor torque",
    "bike.rider torque": "rider torque", "bike.crank torque": "crank torque", "bike.acceleration": "acceleration",
    "bike.slope force": "slope force", "bike.wind force": "wind force", "bike.rolling force": "rolling force",
    "bike.wheel speed": "wheel speed", "bike.angular acceleration": "angular acceleration",
    "motor.electromagnetic torque": "electromagnetic torque", "motor.friction torque": "friction torque",
}

LOGGED = ("bus voltage", "drive current", "battery current", "stack power", "battery electromotive force",
          "battery series resistance")
"""What the engine logs: the energy manager's and the motor controller's measurements; every other output is
evaluated on the logged samples afterwards (:func:`h2loop.sim.output_columns`)."""


def hybrid_bicycle(values, logged=LOGGED, initial_soc: float = 0.7) -> Composite:
    """The connected hybrid bicycle from a parameter set (or mapping) with the keys of ``hung2020_hybrid``.

    ``plant.battery.thermal`` (structural) adds the battery's temperature state, public name ``battery
    temperature`` (trajectory column ``battery temperature [K]``).
    """
    parts = {name: make(cls, values, prefix) for name, (cls, prefix) in COMPONENTS.items()
             if name not in ("battery", "bike")}
    parts["bike"] = make(Bicycle, values, "plant", wind_input=True)
    thermal = bool(values["plant.battery.thermal"])
    parts["battery"] = make(Battery, values, "plant.battery", initial_soc=initial_soc, thermal=thermal)
    parts = {name: parts[name] for name in COMPONENTS}
    names = dict(NAMES, **{"battery.temperature": "battery temperature"}) if thermal else NAMES
    return connect(parts, CONNECTIONS, names=names, logged=logged)

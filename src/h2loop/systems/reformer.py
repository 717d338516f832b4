"""The ethanol steam reformer under decentralised 2×2 PI (parameter set ``garcia2012``; García et al. 2012).

``build(params)`` returns the 285-state plant (:class:`~h2loop.models.reformer.ReformerPlant`), started at
its nominal steady state, with one of the five pairings of Table 1 (``controller.structure``):

====  =============  =============
 S    loop 1 → F_H2  loop 2 → F_CO
====  =============  =============
 1    F_E            F_W
 2    F_E            T_F2
 3    F_W            T_F2
 4    T_in           T_F2
 5    T_F1           T_F2
====  =============  =============

PI gains (parallel form, absolute SI units, spec §15) by ``controller.gain_source``: ``"table3"`` (default)
takes Table 3's row of the chosen structure (``controller.table3``), ``"explicit"`` takes
``controller.kp1/ki1/kp2/ki2``. Actuator limits: flows within ``controller.flow_limits`` ×
nominal, temperatures within nominal × (1 ∓ ``controller.temperature_band``) and
``controller.temperature_limits``. Default signals: the published set-point scenario of the chosen structure
(seed §4: e.g. structure 1, +10 % CO at 50 s and +10 % H2 at 400 s) and the non-manipulated inputs at
their nominal values (a scenario file replaces any of them by name, e.g. a 2 % disturbance step).

Binding (:class:`~h2loop.core.declare.Binding`): the plant reads its declared ``plant.*`` keys
(:data:`h2loop.models.reformer.PARAMETERS`) and the controller its gains ``kp1 .. ki2``. Only the explicit
gains are bound for sweeps without rebuilding: every plant key moves the nominal steady state, and the
default set-points and input signals are relative to it, so a design of a plant key is built on its own (and
a sweep refuses it unless the scenario gives those signals explicitly).
"""

from __future__ import annotations

import numpy as np

from ..controllers.decentralized import DecentralizedPI, Loop
from ..core.declare import Binding, bind
from ..core.errors import ParameterError
from ..core.signal import Constant, Steps
from ..models.reformer import ReformerPlant
from ..models.reformer.reactor import INPUTS, OUTPUTS
from .base import System

__all__ = [
    "build",
    "binding",
    "GAIN_KEYS",
    "make_plant",
    "make_controller",
    "gains",
    "limits",
    "STRUCTURES",
    "SETPOINT_SCENARIOS",
    "REFERENCES",
    "TRACKED",
    "unit",
    "column",
    "nominal_outputs",
]

STRUCTURES = {
    1: ("F_E", "F_W"),
    2: ("F_E", "T_F2"),
    3: ("F_W", "T_F2"),
    4: ("T_in", "T_F2"),
    5: ("T_F1", "T_F2"),
}
"""Table 1: the manipulated inputs of loop 1 (→ F_H2) and loop 2 (→ F_CO) of each structure."""

REFERENCES = ("F_H2 setpoint", "F_CO setpoint")
"""Names of the set-point signals of loop 1 and loop 2 [mol/s]."""

SETPOINT_SCENARIOS = {
    1: {"H2": (400.0, 0.10), "CO": (50.0, 0.10), "duration": 1000.0, "source": "Figs. 1-2"},
    2: {"H2": (7200.0, 0.01), "CO": (500.0, 0.01), "duration": 12000.0, "source": "Fig. 3"},
    3: {"H2": (4000.0, 0.05), "CO": (50.0, 0.10), "duration": 8000.0, "source": "Fig. 4"},
    4: {"H2": (15000.0, 0.01), "CO": (400.0, 0.01), "duration": 25000.0, "source": "section 4, structure 4"},
    5: {"H2": (12000.0, 0.01), "CO": (500.0, 0.01), "duration": 20000.0, "source": "section 4, structure 5"},
}
"""Published set-point changes per structure: (time [s], relative change) of each reference."""

_INPUT_NAMES = tuple(v.name for v in INPUTS)
_VARIABLES = {v.name: v for v in (*INPUTS, *OUTPUTS)}
TRACKED = dict(zip(REFERENCES, ("F_H2", "F_CO"), strict=True))
"""The output each set-point is compared with (its unit is the set-point's)."""


def unit(name: str) -> str:
    """The unit of a plant input or output, or of a set-point (that of the output it tracks)."""
    return _VARIABLES[TRACKED.get(name, name)].unit


def column(name: str) -> str:
    """The trajectory label of a plant input or output or a set-point, ``"F_H2 setpoint [mol/s]"``."""
    return f"{name} [{unit(name)}]"


def make_plant(params, prefix: str = "plant") -> ReformerPlant:
    """The plant with ``<prefix>.nodes`` nodes per stage in ``<prefix>.layout``, bound from its declared keys
    under ``prefix`` (``"plant"`` in ``garcia2012``, ``"plant.reformer"`` in the chain's set)."""
    return ReformerPlant(bind(ReformerPlant.parameters, params, prefix), int(params[f"{prefix}.nodes"]),
                         str(params[f"{prefix}.layout"]))


GAIN_KEYS = ("controller.kp1", "controller.ki1", "controller.kp2", "controller.ki2")


def gains(params, structure: int | None = None) -> tuple[float, float, float, float]:
    """``(kp1, ki1, kp2, ki2)`` by ``controller.gain_source``: Table 3's row of ``structure`` (default
    ``controller.structure``) for ``"table3"``, the ``controller.kp1 .. ki2`` keys for ``"explicit"``."""
    s = int(params["controller.structure"]) if structure is None else int(structure)
    source = params["controller.gain_source"]
    if source == "explicit":
        return tuple(float(params[k]) for k in GAIN_KEYS)
    if source != "table3":
        raise ParameterError("controller.gain_source", source, "one of 'table3', 'explicit'")
    return tuple(float(x) for x in params["controller.table3"][s - 1])


def limits(params, name: str) -> tuple[float, float]:
    """Actuator limits of input ``name`` (spec §15)."""
    u0 = float(params[f"plant.nominal.{name}"])
    if name in ("F_E", "F_W"):
        lo, hi = params["controller.flow_limits"]
        return lo * u0, hi * u0
    band = params["controller.temperature_band"]
    tlo, thi = params["controller.temperature_limits"]
    return max(u0 * (1 - band), tlo), min(u0 * (1 + band), thi)


def make_controller(params, structure: int | None = None, gain_values=None) -> DecentralizedPI:
    """The decentralised PI of ``structure`` (default ``controller.structure``) with ``gain_values``
    ``(kp1, ki1, kp2, ki2)`` (default :func:`gains`)."""
    s = int(params["controller.structure"]) if structure is None else int(structure)
    kp1, ki1, kp2, ki2 = gains(params, s) if gain_values is None else gain_values
    units = {v.name: v for v in INPUTS}
    loops = []
    for name, meas, ref, kp, ki in (
        (STRUCTURES[s][0], TRACKED[REFERENCES[0]], REFERENCES[0], kp1, ki1),
        (STRUCTURES[s][1], TRACKED[REFERENCES[1]], REFERENCES[1], kp2, ki2),
    ):
        lo, hi = limits(params, name)
        loops.append(
            Loop(meas, ref, units[name], float(kp), float(ki), float(params[f"plant.nominal.{name}"]), lo, hi)
        )
    return DecentralizedPI(loops, float(params["controller.sample_time"]))


def nominal_outputs(plant) -> tuple[float, float]:
    """``(F_H2, F_CO)`` of the plant's nominal steady state [mol/s]."""
    p = plant.params
    y = plant.g(0.0, plant.initial_state(p), plant.nominal_inputs(p), p)
    return float(y[0]), float(y[1])


def setpoint_signals(y0, structure: int, scale: float = 1.0) -> dict:
    """The published set-point steps of ``structure`` about the nominal outputs ``y0`` (changes × scale)."""
    sc = SETPOINT_SCENARIOS[structure]
    out = {}
    for ref, key, y in zip(REFERENCES, ("H2", "CO"), y0, strict=True):
        t, d = sc[key]
        out[ref] = Steps([0.0, t], [y, y * (1 + scale * d)])
    return out


def build(params) -> System:
    """Plant at its steady state, the pairing ``controller.structure`` and its published scenario."""
    plant = make_plant(params)
    s = int(params["controller.structure"])
    ctrl = make_controller(params, s)
    y0 = nominal_outputs(plant)
    signals = setpoint_signals(y0, s)
    for name in _INPUT_NAMES:
        if name not in STRUCTURES[s]:
            signals[name] = Constant(float(params[f"plant.nominal.{name}"]))
    overview = tuple(column(n) for n in ("F_H2", REFERENCES[0], "F_CO", REFERENCES[1], *STRUCTURES[s]))
    return System(plant, (ctrl,), signals, overview=overview, summarize=_summary, binding=binding(params, ctrl))


def binding(params, ctrl) -> Binding:
    """The explicit gains → the controller's loops (tree 1); nothing with ``gain_source = "table3"`` (the row
    is chosen by the structure) and no plant key (module docstring: the default signals depend on them)."""
    if params["controller.gain_source"] != "explicit":
        return Binding({})
    return Binding.of([(1, (), "controller", ctrl.parameters)])


def _summary(traj) -> dict:
    out = {}
    for name in ("F_H2", "F_CO"):
        y = np.asarray(traj[f"{name} [mol/s]"])
        out[f"final {name} [mol/s]"] = float(y[-1])
    return out

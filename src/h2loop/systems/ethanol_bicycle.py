"""The ethanol-to-wheel chain in one plant: reformer → condenser → PrOx → buffer → PEM stack → bicycle.

``build(params)`` (parameter set ``ethanol_bicycle``, chain spec) connects, with :func:`h2loop.connect`::

    feed (totaliser) → reformer (σ tubes of garcia2012) → outlet (totaliser) → condenser → prox → buffer
    buffer.H2 pressure, CO pressure → stack (reformate feed) → converter → motor → bike   (models.ebike)
    stack.hydrogen uptake → buffer;   buffer.pressure → condenser;   motor, bike → wheel (shaft meter)

and two controllers: the 1 s :class:`~h2loop.controllers.chain_supervisor.ChainSupervisor` (PrOx air, purge,
buffer-pressure PI cascaded onto structure 1 of the reformer, assist derate) and the bicycle's 10 ms
:class:`~h2loop.controllers.pas_pi.PasPI` with the derate. The plant starts at the steady state of chain spec
§6 (:mod:`.ethanol_bicycle_init`); the default grade is the spec's staircase repeated (:func:`staircase`).
The system definition does not fix a solver: the scenario chooses it.
"""

from __future__ import annotations

import functools

import numpy as np

from ..controllers.chain_supervisor import ChainSupervisor
from ..controllers.decentralized import DecentralizedPI, Loop
from ..controllers.pas_fuzzy import PasFuzzyPID
from ..controllers.pas_pi import PasPI
from ..core.composite import connect
from ..core.declare import Binding, bind, make
from ..core.signal import Constant, Steps
from ..core.variable import Variable
from ..models.buffer import Buffer
from ..models.condenser import Condenser
from ..models.ebike import COMPONENTS as EBIKE
from ..models.ebike import CONNECTIONS as EBIKE_CONNECTIONS
from ..models.ebike import NAMES as EBIKE_NAMES
from ..models.prox import Prox
from ..models.reformer_bundle import ReformerBundle
from ..models.stack import PemStack
from ..models.streams import INERT, SPECIES
from ..models.totaliser import ShaftMeter, Totaliser
from .base import System
from .ethanol_bicycle_init import steady_chain, tube
from .ethanol_bicycle_report import OVERVIEW, metric_reductions, summarize, with_columns
from .ethanol_bicycle_ticks import ChainTicks

__all__ = ["build", "plant", "ticks", "controllers", "signals", "initial_buffer", "binding", "staircase", "NAMES",
           "LOGGED"]

NAMES = {**EBIKE_NAMES, "feed.ethanol feed": "ethanol feed", "feed.water feed": "water feed",
         "feed.ethanol used": "ethanol used", "feed.water used": "water used",
         "outlet.H2 produced": "H2 produced", "prox.H2 oxidised": "H2 oxidised", "prox.air flow": "air to PrOx",
         "prox.lambda": "PrOx lambda", "prox.CO dry": "PrOx CO", "buffer.pressure": "buffer pressure",
         "buffer.H2 inventory": "buffer H2", "buffer.H2 purged": "H2 purged", "buffer.H2 consumed": "H2 consumed",
         "buffer.CO": "anode CO", "buffer.H2 fraction": "anode H2 fraction", "buffer.H2O fraction":
         "anode H2O fraction", "buffer.H2 pressure": "anode H2 pressure", "buffer.purge opening": "purge opening",
         "stack.hydrogen uptake": "stack H2", "wheel.energy": "wheel energy",
         **{f"reformer.{s}": f"reformer {s}" for s in SPECIES}}
"""Public names: the trajectory's column labels of chain spec §11."""
LOGGED = ("reformer H2", "reformer CO", "reformer CO2", "reformer CH4", "reformer EtOH", "reformer AcH",
          "buffer pressure", "anode H2O fraction", "stack voltage")
"""What the engine logs (the controllers' measurements); every other output is evaluated afterwards."""


def _connections():
    out = [("feed.ethanol feed out", "reformer.F_E"), ("feed.water feed out", "reformer.F_W")]
    for s in SPECIES:
        out += [(f"reformer.{s}", f"outlet.{s}"), (f"outlet.{s} out", f"condenser.{s}"),
                (f"condenser.{s}", f"prox.{s}"), (f"prox.{s}", f"buffer.{s}")]
    out += [("buffer.pressure", "condenser.pressure"), ("stack.hydrogen uptake", "buffer.stack uptake"),
            ("buffer.H2 pressure", "stack.H2 pressure"), ("buffer.CO pressure", "stack.CO pressure"),
            ("motor.electromagnetic torque", "wheel.electromagnetic torque"),
            ("motor.friction torque", "wheel.friction torque"), ("bike.wheel speed", "wheel.angular speed")]
    return out + list(EBIKE_CONNECTIONS)


def plant(params, steady=None, logged=LOGGED):
    """The connected chain (module docstring), the reformer started at ``steady`` (default :func:`steady_chain`)."""
    steady = steady_chain(params) if steady is None else steady
    parts = {
        "feed": Totaliser([(("ethanol feed", "mol/s"), ("ethanol used", "mol")),
                           (("water feed", "mol/s"), ("water used", "mol"))]),
        "reformer": ReformerBundle(tube(params), params["plant.reformer.scale"], steady["reformer state"]),
        "outlet": Totaliser([((s, "mol/s"), (f"{s} produced", "mol")) for s in SPECIES]),
        "condenser": make(Condenser, params, "plant.condenser"),
        "prox": make(Prox, params, "plant.prox"),
        "buffer": make(Buffer, params, "plant.buffer"),
        "stack": PemStack(bind(PemStack.declaration("reformate"), params, "plant.stack"), feed="reformate"),
    }
    parts |= {name: make(cls, params, prefix) for name, (cls, prefix) in EBIKE.items() if name != "stack"}
    parts["wheel"] = ShaftMeter()
    return connect(parts, _connections(), names=NAMES, logged=logged)


def controllers(params, steady=None) -> tuple:
    """``(ChainSupervisor, speed loop)`` of the chain, bumpless at ``steady`` (default :func:`steady_chain`); the
    speed loop is :class:`PasPI`, or seed 001's fuzzy-PID (:class:`PasFuzzyPID`) with ``controller.speed_loop =
    "fuzzy"``."""
    steady = steady_chain(params) if steady is None else steady
    sigma = params["plant.reformer.scale"]
    f_e0, f_w0 = sigma * steady["tube inputs"][0], sigma * steady["tube inputs"][1]
    f_h2 = float(steady["reformer outlet"][0])
    cap = sigma * params["controller.buffer.h2_capacity"]
    lo, hi = params["controller.buffer.h2_limits"]
    outer = DecentralizedPI([Loop("buffer pressure", "pressure setpoint", Variable("H2 setpoint", "mol/s"),
                                  params["controller.buffer.kp"], params["controller.buffer.ki"], f_h2,
                                  lo * cap, hi * cap)], params["controller.chain_sample_time"])
    flo, fhi = params["controller.reformer.flow_limits"]
    nom = {n: sigma * params[f"plant.reformer.nominal.{n}"] for n in ("F_E", "F_W")}
    inner = DecentralizedPI([
        Loop("reformer H2", "H2 setpoint", Variable("ethanol feed", "mol/s"), params["controller.reformer.kp1"],
             params["controller.reformer.ki1"], f_e0, flo * nom["F_E"], fhi * nom["F_E"]),
        Loop("reformer CO", "CO setpoint", Variable("water feed", "mol/s"), params["controller.reformer.kp2"],
             params["controller.reformer.ki2"], f_w0, flo * nom["F_W"], fhi * nom["F_W"]),
    ], params["controller.chain_sample_time"])
    sup = ChainSupervisor(bind(ChainSupervisor.parameters, params, "controller"), outer, inner,
                          {"air": steady["air"], "purge": 1.0}, params["controller.chain_sample_time"])
    loop = PasFuzzyPID if params["controller.speed_loop"] == "fuzzy" else PasPI
    pas = make(loop, params, "controller", sample_time=params["controller.sample_time"], derate="PAS derate")
    return sup, pas


def staircase(periods: int = 30, period: float = 120.0) -> Steps:
    """The bicycle's 0 / 1.7 / 2.6 % staircase (40 s each) repeated ``periods`` times (chain spec §9)."""
    times = np.arange(3 * periods) * (period / 3.0)
    return Steps(times, np.tile([0.0, 0.017, 0.026], periods))


def signals(params) -> dict:
    """The default schedules: the staircase route and the nominal furnace and feed temperatures."""
    return {"grade": staircase()} | {
        f"reformer.{n}": Constant(float(params[f"plant.reformer.nominal.{n}"])) for n in ("T_in", "T_F1", "T_F2",
                                                                                          "T_F3")}


def initial_buffer(steady) -> dict:
    """The §6 buffer moles as initial states of the connected chain (for the single-solver :func:`plant`)."""
    held = [f"buffer.{s} inventory" for s in SPECIES]
    return {NAMES.get(k, k): float(n) for k, n in zip(held, steady["buffer"], strict=True)}


def ticks(params, steady=None, speed=None) -> ChainTicks:
    """The chain advanced by the tick scheme of spec §7 (:class:`.ethanol_bicycle_ticks.ChainTicks`)."""
    steady = steady_chain(params) if steady is None else steady
    f_x = steady["prox outlet"]
    inert = np.array([f_x[i] for i in INERT]) / sum(f_x[i] for i in INERT)
    speed = controllers(params, steady)[1] if speed is None else speed
    init = {"p_set": params["controller.buffer.pressure_setpoint"], "x_ref": params["controller.purge.h2_fraction"],
            "derate": params["controller.pas.derate_pressures"]}
    steps = {k: params[f"plant.chain.{k}"] for k in ("coupling_tick", "reformer_step", "buffer_step", "step")}
    return ChainTicks(plant(params, steady), speed, inert, init, **steps)


def binding() -> Binding:
    """Keys applied to a built chain without rebuilding it: the buffer and the pressure set-point.

    Every other key changes the initial steady state (reformer, PrOx, purge, stack demand) or a controller's
    array of loop gains, so a design of it rebuilds the system.
    """
    sup = [p for p in ChainSupervisor.parameters if p.full_key("controller") in _BOUND]
    targets = Binding.of([(0, ("chain", "buffer"), "plant.buffer", Buffer.parameters), (1, (), "controller", sup)])
    extra = {"controller.buffer.pressure_setpoint": ((0, ("init", "p_set")),)}  # the initial buffer reads it too
    out = {k: v for k, v in targets.targets.items() if k in _BOUND}
    for k, v in extra.items():
        out[k] = out.get(k, ()) + v
    return Binding(out)


_BOUND = ("plant.buffer.volume", "plant.buffer.valve_coefficient", "controller.buffer.pressure_setpoint")


def build(params) -> System:
    """The chain at its §6 steady state under the tick scheme (solver ``"cosim"``), the supervisor, the staircase."""
    steady = steady_chain(params)
    plant_ = ticks(params, steady)
    sup = controllers(params, steady)[0]
    tick = float(params["controller.chain_sample_time"])
    return System(plant_, (sup,), signals(params), overview=OVERVIEW, summarize=summarize,
                  postprocess=lambda traj: with_columns(traj, plant_.chain, params), binding=binding(),
                  reductions=functools.partial(metric_reductions, tick=tick))

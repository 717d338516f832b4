"""Runnable systems built from parameter sets: the glue between models, controllers and scenario files.

Each entry of :data:`SYSTEMS` is a module defining ``build(params) -> System``; modules are imported only when
a system is used, so ``h2loop --help`` stays fast.
"""

from __future__ import annotations

import importlib

from ..core.errors import UnknownNameError
from .base import System as System

SYSTEMS = {
    "first_order_pi": "h2loop.systems.first_order_pi",
    "bicycle": "h2loop.systems.bicycle",
    "conveyor": "h2loop.systems.conveyor",
    "reformer": "h2loop.systems.reformer",
    "ethanol_bicycle": "h2loop.systems.ethanol_bicycle",
    "hybrid_bicycle": "h2loop.systems.hybrid_bicycle",
}


def get_system(name: str):
    """The module of system ``name`` (with its ``build`` function)."""
    if name not in SYSTEMS:
        raise UnknownNameError("system", name, SYSTEMS)
    return importlib.import_module(SYSTEMS[name])


def build(params, distance_signals=None) -> System:
    """Build the system a parameter set names, from that set's values.

    ``distance_signals``: a scenario's signals by distance (name → :class:`h2loop.io.route_signal.DistanceSignal`),
    for a system that declares them in ``DISTANCE_SIGNALS`` (the hybrid bicycle's ``grade``: a user's route).
    """
    module = get_system(params.system)
    if not distance_signals:
        return module.build(params)
    for name in distance_signals:
        if name not in getattr(module, "DISTANCE_SIGNALS", ()):
            from ..core.errors import ScenarioError

            raise ScenarioError(f"signals.{name}: a signal by distance (a route) needs a system that rides one "
                                f"(hybrid_bicycle); parameter set {params.name!r} builds system {params.system!r}")
    return module.build(params, distance_signals)

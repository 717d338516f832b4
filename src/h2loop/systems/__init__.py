"""Runnable systems built from parameter sets: the glue between models, controllers and scenario files.

Each entry of :data:`SYSTEMS` is a module defining ``build(params) -> System``; modules are imported only when
a system is used, so ``h2loop --help`` stays fast. A parameter set outside the package may name its own
system as ``module:function`` (``system = "thermal:build"``): ``module`` is imported from the folder of the
set's file and ``function(params) -> System`` builds it (``docs/extending.md``).
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

from ..core.errors import H2loopError, ParameterError, ScenarioError, UnknownNameError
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


def builder(params):
    """The ``build(params) -> System`` function of the system ``params`` names (registered or ``module:function``)."""
    name = params.system
    if ":" not in name:
        return get_system(name).build
    module, _, function = name.partition(":")
    folder = Path(params.path).parent if params.path else Path.cwd()
    mod = _user_module(module, folder, name)
    fn = getattr(mod, function, None)
    if not callable(fn):
        raise ParameterError("set.system", name, f"a function {function!r} defined in {mod.__file__}")
    return fn


def _user_module(module: str, folder: Path, name: str):
    """Import ``module`` from ``folder`` (a file ``module.py`` or a package beside the parameter set)."""
    parts = module.split(".")
    if not all(p.isidentifier() for p in parts):
        raise ParameterError("set.system", name, "'module:function' with a Python module name, e.g. 'thermal:build'")
    top = folder / parts[0]
    if not (top.with_suffix(".py").is_file() or (top / "__init__.py").is_file()):
        raise ParameterError("set.system", name, f"a module {parts[0]}.py (or a package {parts[0]}/) in {folder}, "
                             "the folder of the parameter set")
    loaded = sys.modules.get(parts[0])
    if loaded is not None and not _inside(getattr(loaded, "__file__", None), folder):
        raise H2loopError(f"set.system = {name!r}: another module named {parts[0]!r} is already imported (from "
                          f"{loaded.__file__}); give the module in {folder} another name")
    sys.path.insert(0, str(folder))
    try:
        return importlib.import_module(module)
    finally:
        sys.path.remove(str(folder))


def _inside(file, folder: Path) -> bool:
    return file is not None and Path(file).resolve().is_relative_to(folder.resolve())


def build(params, distance_signals=None) -> System:
    """Build the system the parameter set names, from that set's values.

    ``distance_signals``: a scenario's signals by distance (name → :class:`h2loop.io.route_signal.DistanceSignal`),
    for a system whose module declares them in ``DISTANCE_SIGNALS`` (the hybrid bicycle: a user's route).
    """
    fn = builder(params)
    if not distance_signals:
        return fn(params)
    for name in distance_signals:
        if name not in getattr(sys.modules.get(fn.__module__), "DISTANCE_SIGNALS", ()):
            raise ScenarioError(f"signals.{name}: a signal by distance (a route) needs a system that rides one "
                                f"(hybrid_bicycle); parameter set {params.name!r} builds system {params.system!r}")
    return fn(params, distance_signals)

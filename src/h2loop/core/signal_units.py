"""The unit of every signal of a scenario: declared, or taken from what the signal feeds.

A signal feeds a plant input, or a controller reads it: as the reference of a measurement it tracks
(:meth:`~h2loop.core.controller.AbstractController.tracks`: a set-point for ``F_H2`` in mol/s is in mol/s), or
in place of one of its outputs. Its unit is then that input's, that measurement's or that output's — nothing is
guessed from the signal's name. A unit declared for the signal (``unit = "mol/s"`` in a scenario file, the
``units`` of a :class:`~h2loop.core.scenario.Scenario`, or a label in the name, ``"speed reference [rpm]"``)
must equal it; a signal that feeds nothing with a unit is dimensionless (``-``) unless declared. The engine
logs each signal as ``name [unit]``.
"""

from __future__ import annotations

import re

from .errors import ParameterError, UnknownNameError

__all__ = ["signal_units", "signal_label", "units_equal"]

_LABEL = re.compile(r"\[([^\]]*)\]\s*$")


def units_equal(a: str, b: str) -> bool:
    """Whether two unit strings are the same unit as written (spaces and ``·``/``*`` products aside)."""
    def norm(u):
        return u.replace(" ", "").replace("·", "").replace("*", "")

    return norm(a) == norm(b) or {norm(a), norm(b)} <= {"-", "", "1"}


def _fed(plant, controllers) -> dict:
    """``{signal name: [(unit, what it feeds)]}`` of every name a signal could feed."""
    fed: dict = {}
    for v in plant.inputs:
        fed.setdefault(v.name, []).append((v.unit, f"input {v.name!r} of {type(plant).__name__}"))
    measured = {}
    for v in (*plant.states, *plant.outputs):
        measured[v.name] = measured[v.label] = v
    for c in controllers:
        for v in c.outputs:
            measured.setdefault(v.name, v)
            fed.setdefault(v.name, []).append((v.unit, f"output {v.name!r} of {type(c).__name__}"))
    for c in controllers:
        for ref, meas in c.tracks().items():
            v = measured.get(meas)
            if v is not None:
                fed.setdefault(ref, []).append((v.unit, f"{type(c).__name__}'s reference for {meas!r}"))
    return fed


def signal_units(plant, controllers, signals, declared=None) -> dict:
    """``{signal name: unit}`` of ``signals`` (names), checked against the ``declared`` units (module docstring).

    Raises
    ------
    ParameterError
        A declared unit that differs from the unit of what the signal feeds, or a signal feeding two things in
        different units.
    UnknownNameError
        A unit declared for a name that is not a signal.
    """
    declared = dict(declared or {})
    for name in declared:
        if name not in signals:
            raise UnknownNameError("signal (a unit is declared for it)", name, list(signals))
    fed = _fed(plant, tuple(controllers))
    out = {}
    for name in signals:
        own = declared.get(name)
        label = _LABEL.search(name)
        if label is not None:
            if own is not None and not units_equal(own, label[1]):
                raise ParameterError(f"signals.{name}.unit", own, f"[{label[1]}], the unit in the signal's name")
            own = label[1]
        targets = fed.get(name, [])
        for unit, what in targets:
            if not units_equal(unit, targets[0][0]):
                raise ParameterError(f"signals.{name}", f"[{targets[0][0]}] for {targets[0][1]}",
                                     f"one unit: it also feeds {what} in [{unit}]")
            if own is not None and not units_equal(own, unit):
                raise ParameterError(f"signals.{name}.unit", own, f"[{unit}]: the signal feeds {what}")
        out[name] = targets[0][0] if targets else (own if own is not None else "-")
    return out


def signal_label(name: str, unit: str) -> str:
    """The column label of signal ``name``: the name itself when it holds its unit, else ``name [unit]``."""
    return name if _LABEL.search(name) else f"{name} [{unit}]"

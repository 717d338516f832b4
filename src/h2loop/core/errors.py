"""Error types of h2loop.

Every error a user can cause is a subclass of :class:`H2loopError`. The command-line tool prints its message and
exits with status 2, without a traceback. Messages name the parameter, its value and what would be valid.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "H2loopError",
    "ParameterError",
    "ScenarioError",
    "SimulationError",
    "UnknownNameError",
    "suggest",
]


class H2loopError(ValueError):
    """Base class of the errors a user's input can cause."""


class ParameterError(H2loopError):
    """A parameter value outside its valid range (or of the wrong type)."""

    def __init__(self, name: str, value, valid: str, hint: str = ""):
        self.name, self.value, self.valid = name, value, valid
        msg = f"{name} = {value!r} is out of range: valid is {valid}"
        super().__init__(msg + (f". {hint}" if hint else ""))


class UnknownNameError(H2loopError, KeyError):
    """A name (parameter key, signal, model, parameter set) that does not exist, with close matches."""

    def __init__(self, kind: str, name: str, known: Iterable[str], *, listing: bool = False):
        """``listing``: name every known entry after the close matches, however many there are."""
        self.kind, self.name = kind, name
        known = sorted(known)
        close = difflib.get_close_matches(name, known, n=3, cutoff=0.6)
        msg = f"unknown {kind} {name!r}"
        if close:
            msg += "; did you mean " + " or ".join(repr(c) for c in close) + "?"
        if listing and known:
            msg += (" Valid: " if close else "; valid: ") + ", ".join(known)
        elif known and not close and len(known) <= 12:
            msg += "; known: " + ", ".join(known)
        super().__init__(msg)

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return self.args[0]


class ScenarioError(H2loopError):
    """A scenario or sweep file that cannot be read or does not validate."""


class SimulationError(H2loopError):
    """A simulation that failed at run time (solver failure, NaN or a run-time range check)."""


def suggest(name: str, known: Iterable[str]) -> str:
    """Return ``"; did you mean 'x'?"`` for the closest of ``known``, or an empty string."""
    close = difflib.get_close_matches(name, sorted(known), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""

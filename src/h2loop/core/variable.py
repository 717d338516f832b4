"""Named signals with units.

A :class:`Variable` is a name and an SI unit; its ``label`` (``"speed [m/s]"``) is the column name in every
trajectory, as PyBaMM names its parameters. Dynamics use SI inside; other units appear only at the edges.
"""

from __future__ import annotations

import dataclasses

__all__ = ["Variable", "variables", "labels"]


@dataclasses.dataclass(frozen=True)
class Variable:
    """A named scalar signal.

    Parameters
    ----------
    name : str
        Human-readable name without unit, e.g. ``"speed"``.
    unit : str
        Unit in brackets-free form, e.g. ``"m/s"``; ``"-"`` for dimensionless.
    description : str
        One line saying what the signal is.
    """

    name: str
    unit: str = "-"
    description: str = ""

    @property
    def label(self) -> str:
        """The column name, ``"name [unit]"``."""
        return f"{self.name} [{self.unit}]"


def variables(*specs) -> tuple[Variable, ...]:
    """Build a tuple of variables from ``(name, unit)`` or ``(name, unit, description)`` tuples."""
    out = []
    for s in specs:
        out.append(s if isinstance(s, Variable) else Variable(*s))
    names = [v.name for v in out]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"duplicate variable names: {dup}")
    return tuple(out)


def labels(vs) -> tuple[str, ...]:
    """The labels of a sequence of variables."""
    return tuple(v.label for v in vs)

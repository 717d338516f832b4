"""Units of controller gains from the units of what a controller reads and writes (for its declared parameters).

A PID writing volts from a speed in rpm has ``Kp`` in V/rpm, ``Ki`` in V/(rpm s) and ``Kd`` in V s/rpm
(parallel form); dimensionless signals give ``-``, ``1/s`` and ``s``. The strings match the units parameter
sets write, so :func:`h2loop.core.declare.bind` can check a set's gains against the loop they feed.
"""

from __future__ import annotations

__all__ = ["ratio", "per_second", "times_second"]

_NONE = ("", "-", "1")


def _group(unit: str) -> str:
    return f"({unit})" if " " in unit or "/" in unit else unit


def ratio(num: str, den: str) -> str:
    """``num / den`` (``-`` for a dimensionless side)."""
    if den in _NONE:
        return "-" if num in _NONE else num
    return f"1/{_group(den)}" if num in _NONE else f"{num}/{_group(den)}"


def per_second(num: str, den: str) -> str:
    """``num / (den s)``: an integral gain."""
    return ratio(num, "s" if den in _NONE else f"{den} s")


def times_second(num: str, den: str) -> str:
    """``num s / den``: a derivative gain."""
    head = "s" if num in _NONE else f"{num} s"
    return head if den in _NONE else f"{head}/{_group(den)}"

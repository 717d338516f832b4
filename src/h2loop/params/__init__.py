"""The registry of parameter sets: every ``*.toml`` file in this folder is one set, named by its file.

``names()`` lists them, ``load(name)`` reads and validates one (see :mod:`h2loop.core.parameters` for the
format). A test loads every entry. A set of the user's own, outside the package, is a ``.toml`` file:
:func:`resolve` takes a registered name or such a file's path (relative to a scenario's folder), and the set
may name its system as ``module:function`` in its own folder (:func:`h2loop.systems.build`).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from ..core.errors import UnknownNameError
from ..core.parameters import ParameterSet

_HERE = Path(__file__).parent


def names() -> list[str]:
    """Names of all registered parameter sets."""
    return sorted(p.stem for p in _HERE.glob("*.toml"))


@cache
def load(name: str) -> ParameterSet:
    """Read parameter set ``name`` (e.g. ``"hung2020"``)."""
    path = _HERE / f"{name}.toml"
    if not path.is_file():
        raise UnknownNameError("parameter set", name, names())
    ps = ParameterSet.from_toml(path)
    if ps.name != name:
        from ..core.errors import ScenarioError

        raise ScenarioError(f"{path.name}: [set] name is {ps.name!r}, expected {name!r} (the file's name)")
    return ps


def is_file_name(name: str) -> bool:
    """Whether ``name`` names a parameter-set file (ends in ``.toml``) rather than a registered set."""
    return name.endswith(".toml")


def load_file(path, given: str | None = None) -> ParameterSet:
    """Read the parameter-set file ``path`` (a user's own set; read afresh at every call); ``given``: the name
    as the user wrote it, for the error."""
    p = Path(path)
    if not p.is_file():
        from ..core.errors import ParameterError

        raise ParameterError("params", given or str(path), f"an existing parameter-set file (looked for "
                             f"{p.resolve()})")
    return ParameterSet.from_toml(p.resolve())


def resolve(name: str, base=None) -> ParameterSet:
    """The set ``name``: a registered name (``"hung2020"``) or a ``.toml`` file relative to ``base``."""
    if is_file_name(name):
        return load_file(Path(base or ".") / name, name)
    return load(name)


def path(name: str) -> Path:
    """The file of a data asset shipped with the parameter sets (e.g. ``"maghfiroh2020_kp.fis"``)."""
    p = _HERE / name
    if not p.is_file():
        raise UnknownNameError("parameter file", name, [q.name for q in _HERE.iterdir() if q.is_file()])
    return p

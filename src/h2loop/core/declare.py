"""Declared parameters: a component names the parameters it reads, and one generic binding fills its pytree.

As PyBaMM's models declare ``Parameter("Negative electrode thickness [m]")`` and ``ParameterValues`` binds them,
an h2loop component (plant or controller) lists :class:`Param` entries on its class::

    class Buffer(AbstractPlant):
        parameters = (Param("volume", "m^3"), Param("temperature", "K"),
                      Param("gas_constant", "J/(mol K)", key="plant.constants.gas_constant"))

Each entry says which key of a parameter set it reads — relative to the component's prefix (``plant.buffer.`` →
``plant.buffer.volume``) or absolute (``key=``, for a number another component owns, such as a physical constant
or the motor constant a controller needs) — its unit, and where the number goes in the component's ``params``
pytree (``path``, default the relative key split at dots). :func:`bind` reads a :class:`ParameterSet` into that
pytree once, checking every key exists and that the set's unit is the declared one; :class:`Binding` records,
for every key, which leaves of a system's pytrees it feeds, so that a design (a mapping of keys to numbers) is
applied to the already-built system without rebuilding it (:meth:`Binding.apply`), and a list of designs gives
a stacked pytree for ``batch``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import numpy as np

from .errors import H2loopError, ParameterError

__all__ = ["Param", "bind", "Binding", "declared", "make"]


@dataclasses.dataclass(frozen=True)
class Param:
    """One parameter a component reads.

    Parameters
    ----------
    name : str
        Key relative to the component's prefix (``"cells"``, ``"motor.resistance"``).
    unit : str
        The unit the equations expect (SI); the parameter set must give the key in this unit.
    key : str, optional
        Absolute key instead of ``prefix + name`` (a number owned by another component or shared).
    path : tuple of str, optional
        Where the value goes in the component's ``params`` pytree (default ``name.split(".")``).
    """

    name: str
    unit: str = "-"
    key: str | None = None
    path: tuple[str, ...] | None = None

    def full_key(self, prefix: str) -> str:
        """The parameter-set key this entry reads under ``prefix`` (``"plant.stack"`` or ``"plant.stack."``)."""
        if self.key is not None:
            return self.key
        prefix = prefix.rstrip(".")
        return f"{prefix}.{self.name}" if prefix else self.name

    @property
    def where(self) -> tuple[str, ...]:
        """The path in the pytree."""
        return self.path if self.path is not None else tuple(self.name.split("."))


def declared(component) -> tuple[Param, ...]:
    """The :class:`Param` entries a component class (or instance) declares."""
    return tuple(getattr(component, "parameters", ()) or ())


def _units_equal(a: str, b: str) -> bool:
    def norm(u):
        return u.replace(" ", "").replace("·", "").replace("*", "")

    return norm(a) == norm(b) or {norm(a), norm(b)} <= {"-", "", "1"}


def bind(params: Sequence[Param], values, prefix: str = "") -> dict:
    """The nested ``params`` pytree of a component from a parameter set (or a plain mapping of keys).

    Parameters
    ----------
    params : sequence of Param
        The component's declaration (:func:`declared`).
    values : ParameterSet or mapping of key to value
        With a :class:`ParameterSet` every unit is checked against the declaration.
    prefix : str
        The component's prefix in the set, e.g. ``"plant.stack"``.

    Raises
    ------
    ParameterError
        For a key the set does not have, or a unit that differs from the declared one.
    """
    out: dict = {}
    for p in params:
        key = p.full_key(prefix)
        value = _lookup(values, key, p)
        node = out
        for part in p.where[:-1]:
            node = node.setdefault(part, {})
        node[p.where[-1]] = _number(value)
    return out


def _lookup(values, key: str, p: Param):
    parameter = getattr(values, "parameters", None)
    if parameter is not None:  # a ParameterSet: check the unit too
        if key not in parameter:
            raise ParameterError(key, None, f"a value in [{p.unit}] (the key is missing from parameter set "
                                 f"{getattr(values, 'name', '?')!r})")
        entry = parameter[key]
        if not _units_equal(entry.unit, p.unit):
            raise ParameterError(key, f"{entry.value!r} [{entry.unit}]", f"a value in [{p.unit}] (the unit the "
                                 "component's equations expect)")
        return entry.value
    if key not in values:
        raise ParameterError(key, None, f"a value in [{p.unit}] (the key is missing)")
    return values[key]


def _number(value):
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, list):
        return np.asarray(value, dtype=float)
    return value


@dataclasses.dataclass(frozen=True)
class Binding:
    """Which leaves of a system's parameter pytrees each parameter-set key feeds.

    ``targets[key]`` is a tuple of ``(tree, path)``: ``tree`` indexes the system's trees (0 the plant, ``1 + i``
    controller ``i``), ``path`` the nested dict keys down to the leaf. A key may feed several leaves (a
    controller reading a plant constant); its one value goes to all of them.
    """

    targets: Mapping[str, tuple[tuple[int, tuple[str, ...]], ...]]

    @classmethod
    def of(cls, components: Sequence[tuple[int, tuple[str, ...], str, Sequence[Param]]]) -> Binding:
        """From ``(tree, path prefix in the tree, key prefix in the set, declaration)`` per component."""
        targets: dict = {}
        for tree, root, prefix, params in components:
            for p in params:
                targets.setdefault(p.full_key(prefix), []).append((tree, tuple(root) + p.where))
        return cls({k: tuple(v) for k, v in targets.items()})

    def __contains__(self, key) -> bool:
        return key in self.targets

    def keys(self):
        """Every key bound."""
        return self.targets.keys()

    def apply(self, trees: Sequence, values: Mapping[str, object]) -> tuple:
        """Copies of ``trees`` with ``values`` (key → number, already validated) set at their leaves.

        Raises
        ------
        H2loopError
            For a key this binding does not feed (a structural key: it changes what is built, not numbers).
        """
        trees = [_copy(t) for t in trees]
        for key, value in values.items():
            if key not in self.targets:
                raise H2loopError(f"{key} is not a number of the built system (it changes its structure); "
                                  f"numbers are: {', '.join(sorted(self.targets)[:8])}, ...")
            for tree, path in self.targets[key]:
                node = trees[tree]
                for part in path[:-1]:
                    node = node[part]
                node[path[-1]] = value if _is_jax(value) else np.asarray(_number(value), dtype=float)
        return tuple(trees)


def _is_jax(value) -> bool:
    """A JAX array or tracer: kept as it is, so that a design can be traced (gradients through a binding)."""
    return type(value).__module__.startswith("jax")


def _copy(tree):
    if isinstance(tree, Mapping):
        return {k: _copy(v) for k, v in tree.items()}
    return tree


def make(cls, values, prefix: str = "", **kwargs):
    """``cls(bind(cls.parameters, values, prefix), **kwargs)``: a component built from a parameter set."""
    return cls(bind(declared(cls), values, prefix), **kwargs)

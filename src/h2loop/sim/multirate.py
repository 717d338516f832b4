"""Multirate co-simulation of a composite plant: groups of components, each with its own solver.

A :class:`~h2loop.core.Composite` may run as groups of its components (``SolverOptions.groups``): each group is
advanced over the communication tick ``[t_n, t_{n+1}]`` by its own solver — a stiff reactor by the block
Rosenbrock ROS3 with steps of seconds, a bicycle's current loop by 1 ms RK4 — while the states of the other
groups are held at their values at ``t_n`` (a Jacobi scheme: every group reads the others' tick-start values, so
the groups are independent within a tick and their order does not matter). Components named in no group form
one more group with the scenario's main solver.

Coupling error: what a group reads from another is held over the tick instead of following it, an O(T) error
in the coupled signals for a tick T (first order; measured against a single-solver reference in
``tests/test_multirate.py``). Use it when the coupled signals change little over a tick — a reformer's outlet
flow seen by a hydrogen buffer at 0.1-1 s ticks — and keep tightly coupled components (a motor and its
converter, an algebraic path) in one group, whose states are integrated together.

A group is integrated as a plant of its own (:class:`Group`): its states are the group's, its inputs the
composite's inputs plus the held states of the other groups, so a solver treats both as constants over the tick
(RK4 packs what depends only on them once per tick).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.errors import H2loopError, UnknownNameError
from ..core.plant import AbstractPlant
from ..core.variable import Variable

__all__ = ["Group", "multirate_advance", "group_indices"]


def group_indices(comp, names) -> tuple[int, ...]:
    """State indices of the components ``names`` of ``comp`` (in state order)."""
    idx = []
    for n in names:
        if n not in comp._index:
            raise UnknownNameError("component (in simulation.groups)", n, comp._names)
        a, b = comp._offsets[comp._index[n]]
        idx += range(a, b)
    return tuple(idx)


class Group(AbstractPlant):
    """The states ``index`` of a composite, integrated with the composite's other states held."""

    composite: AbstractPlant
    params: object
    index: tuple = eqx.field(static=True)
    others: tuple = eqx.field(static=True)
    single: str | None = eqx.field(static=True)
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True, default=())

    def __init__(self, composite, names):
        self.composite, self.params = composite, composite.params
        self.index = group_indices(composite, names)
        n = len(composite.states)
        self.others = tuple(i for i in range(n) if i not in set(self.index))
        self.single = names[0] if len(names) == 1 else None
        self.states = tuple(composite.states[i] for i in self.index)
        held = tuple(Variable(f"held {composite.states[i].name}", composite.states[i].unit) for i in self.others)
        self.inputs = tuple(composite.inputs) + held

    def _full(self, x, u):
        n = len(self.composite.states)
        m = len(self.composite.inputs)
        full = jnp.zeros((n,), dtype=jnp.result_type(x, u))
        full = full.at[jnp.asarray(self.index, dtype=int)].set(x)
        if self.others:
            full = full.at[jnp.asarray(self.others, dtype=int)].set(u[m:])
        return full, u[:m]

    def f(self, t, x, u, p):
        full, uc = self._full(x, u)
        return self.composite.f(t, full, uc, p)[jnp.asarray(self.index, dtype=int)]

    def constrain(self, x, p):
        return x  # applied to the whole state after every group has advanced

    def block_structure(self):
        """A one-component group keeps that component's block structure."""
        if self.single is None:
            return None
        plant = self.composite.components[self.single]
        return plant.block_structure() if hasattr(plant, "block_structure") else None


def multirate_advance(plant, groups, make_advance):
    """``advance(t0, dt, x, u, p) -> (x1, status)`` advancing each group by its own solver.

    Parameters
    ----------
    plant : Composite
    groups : sequence of (tuple of str, options)
        Component names of each group and the options ``make_advance`` needs for it.
    make_advance : callable
        ``make_advance(group_plant, options) -> advance`` (the engine's single-plant solver factory).
    """
    from ..core.composite import Composite

    if not isinstance(plant, Composite):
        raise H2loopError(f"simulation.groups needs a composite plant (h2loop.connect), not {type(plant).__name__}")
    named = [n for names, _ in groups for n in names]
    dup = sorted({n for n in named if named.count(n) > 1})
    if dup:
        raise H2loopError(f"simulation.groups: components {dup} are in more than one group")
    rest = tuple(n for n in plant._names if n not in named and len(plant.components[n].states))
    parts = []
    for names, opts in groups:
        g = Group(plant, tuple(names))
        if g.index:
            parts.append((g, make_advance(g, opts)))
    if rest:
        g = Group(plant, rest)
        parts.append((g, make_advance(g, None)))

    def advance(t0, dt, x, u, p):
        x1 = x
        status = jnp.zeros((), jnp.int32)
        for g, adv in parts:
            ug = jnp.concatenate([u, x[jnp.asarray(g.others, dtype=int)]]) if g.others else u
            xg, st = adv(t0, dt, x[jnp.asarray(g.index, dtype=int)], ug, p)
            x1 = x1.at[jnp.asarray(g.index, dtype=int)].set(xg)
            status = jnp.maximum(status, st)
        return plant.constrain(x1, p), status

    return advance

"""``Multirate``: co-simulation of a composite plant, groups of components each advanced by its own solver.

A :class:`~h2loop.core.Composite` may run as groups of its components: each group is advanced over the
interval (the communication tick) ``[t_n, t_{n+1}]`` by its own solver — a stiff reactor by the block Rosenbrock
ROS3 with steps of seconds, a bicycle's current loop by 1 ms RK4 — while the states of the other groups are held
at their values at ``t_n`` (a Jacobi scheme: every group reads the others' tick-start values, so the groups are
independent within a tick and their order does not matter). The components named in no group form one more
group, advanced by ``rest``.

Coupling error: what a group reads from another is held over the tick instead of following it, an O(T) error
in the coupled signals for a tick T (first order; measured against the analytic solution of two cascaded lags
in ``tests/test_connect.py``). Use it when the coupled signals change little over a tick — a reformer's outlet
flow seen by a hydrogen buffer at 0.1-1 s ticks — and keep tightly coupled components (a motor and its
converter, an algebraic path) in one group, whose states are integrated together.

A group is integrated as a plant of its own (:class:`Group`): its states are the group's, its inputs the
composite's inputs plus the held states of the other groups, so a solver treats both as constants over the tick
(RK4 packs what depends only on them once per tick). The solver state is the tuple of the groups' solver
states; as the held states change from tick to tick, a group's solver sees new inputs each tick and restarts
from the tick's state (keeping what its contract lets it keep, such as a step size).
"""

from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp

from ...core.errors import H2loopError, UnknownNameError
from ...core.plant import AbstractPlant
from ...core.solver import AbstractSolver
from ...core.variable import Variable

__all__ = ["Multirate", "Group", "group_indices"]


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
        return self.composite.components[self.single].block_structure()

    def held_inputs(self, x, u):
        """The group's inputs at the composite's state ``x`` and inputs ``u``: ``u`` and the others' states."""
        return jnp.concatenate([u, x[jnp.asarray(self.others, dtype=int)]]) if self.others else u


class Multirate(AbstractSolver):
    """Each group of a composite's components advanced by its own solver, the other groups' states held.

    Parameters
    ----------
    groups : tuple of (tuple of str, AbstractSolver)
        Component names of each group and the solver that advances it.
    rest : AbstractSolver or None
        The solver of the components named in no group (advanced together); ``None`` when every component with
        states is in a group.

    Example: ``Multirate(((("reformer",), ROS3(1e-6)),), rest=RK4(1e-3))``. A scenario file says the same with
    ``[[simulation.groups]]`` tables (:class:`~h2loop.core.SolverOptions` ``groups``).
    """

    groups: tuple
    rest: AbstractSolver | None = None
    name: ClassVar[str] = "multirate"

    def __check_init__(self):
        for names, solver in self.groups:
            if not names or not all(isinstance(n, str) for n in names):
                raise H2loopError(f"Multirate: a group's components must be a non-empty tuple of names, not "
                                  f"{names!r}")
            if not isinstance(solver, AbstractSolver) or isinstance(solver, Multirate):
                raise H2loopError(f"Multirate: group {list(names)} needs a single-plant solver, not "
                                  f"{type(solver).__name__}")
        named = [n for names, _ in self.groups for n in names]
        dup = sorted({n for n in named if named.count(n) > 1})
        if dup:
            raise H2loopError(f"simulation.groups: components {dup} are in more than one group")

    def check(self, plant):
        self._parts(plant)

    def _parts(self, plant) -> list[tuple[Group, AbstractSolver]]:
        from ...core.composite import Composite

        if not isinstance(plant, Composite):
            raise H2loopError(f"simulation.groups needs a composite plant (h2loop.connect), not "
                              f"{type(plant).__name__}")
        named = {n for names, _ in self.groups for n in names}
        rest = tuple(n for n in plant._names if n not in named and len(plant.components[n].states))
        parts = [(Group(plant, tuple(names)), s) for names, s in self.groups]
        parts = [(g, s) for g, s in parts if g.index]
        if rest:
            if self.rest is None:
                raise H2loopError(f"Multirate: components {list(rest)} are in no group and no rest solver is "
                                  "given: add them to a group or pass rest=")
            parts.append((Group(plant, rest), self.rest))
        return parts

    def init(self, plant, t0, x0, u, p):
        return tuple(s.init(g, t0, x0[jnp.asarray(g.index, dtype=int)], g.held_inputs(x0, u), p)
                     for g, s in self._parts(plant))

    def advance(self, plant, t0, dt, x, u, p, state):
        x1 = x
        status = jnp.zeros((), jnp.int32)
        new = []
        for (g, s), sg in zip(self._parts(plant), state, strict=True):
            ix = jnp.asarray(g.index, dtype=int)
            xg, sg, st = s.advance(g, t0, dt, x[ix], g.held_inputs(x, u), p, sg)
            x1 = x1.at[ix].set(xg)
            status = jnp.maximum(status, st)
            new.append(sg)
        return plant.constrain(x1, p), tuple(new), status

    def batched(self):
        return Multirate(tuple((names, s.batched()) for names, s in self.groups),
                         None if self.rest is None else self.rest.batched())

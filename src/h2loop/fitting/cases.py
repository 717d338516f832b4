"""The scenarios of a fit, run together: each case a scenario with its own fixed values, alike cases vmapped.

A fit may span several scenarios (a published figure each: another cell count, pressure or grade). A case is
``(system, scenario, fixed)``: ``fixed`` are numbers of the system's binding set for that case alone (e.g.
``{"plant.stack.cells": 10.0}``). Cases that share one built system and scenario (the same objects) differ
only in such numbers, so they run as one ``jax.vmap``-ed simulation over their designs (:class:`Group`): one
compilation and one loop for the whole family. Every case's columns are the logged ones and, computed from the
logged samples with the same equations, the plant's outputs the engine does not log (stack power, propulsion
force, flows): :func:`h2loop.sim.output_columns` traced with ``jax.numpy``, so they are differentiable too.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import H2loopError, UnknownNameError
from ..sim.engine import run
from ..sim.plan import make_plan
from .gradient import Gradient, configure

__all__ = ["Case", "Group", "make_groups"]


@dataclasses.dataclass(frozen=True)
class Case:
    """One scenario of a fit: a built system, its scenario and the binding numbers fixed for this case."""

    system: object
    scenario: object
    fixed: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True, eq=False)
class Group:
    """Cases sharing one system and scenario, simulated as one batch; ``needed`` columns kept per case."""

    labels: tuple[str, ...]
    system: object
    scenario: object
    plan: object
    fixed: tuple[dict, ...]
    needed: tuple[str, ...]
    times: np.ndarray  # logged times [s]
    _logged: tuple[int | None, ...]  # index of each needed column among the logged ones, None: an output

    def columns(self, values: dict) -> dict:
        """``{label: {column: array over the logged samples}}`` of every case with the free ``values``."""
        trees = [self.system.values_for(fixed | values) for fixed in self.fixed]
        one = self._one_design
        if len(trees) == 1:
            out = jax.tree_util.tree_map(lambda a: a[None], one(*trees[0]))
        else:
            pp = _stack([t[0] for t in trees])
            cps = _stack([t[1] for t in trees])
            out = jax.vmap(one)(pp, cps)
        return {label: {c: out[c][i] for c in self.needed} for i, label in enumerate(self.labels)}

    def _one_design(self, pp, cps):
        rows, _, _ = run(self.system.plant, self.system.controllers, dict(self.scenario.signals), pp, cps,
                         self.plan)
        outputs = None
        cols = {}
        for c, i in zip(self.needed, self._logged, strict=True):
            if i is not None:
                cols[c] = rows[:, i]
                continue
            if outputs is None:
                outputs = _outputs(self.system.plant, self.plan, rows, pp)
            cols[c] = outputs[c]
        return cols


def _stack(trees):
    def leaf(*xs):
        return jnp.stack([jnp.asarray(x) for x in xs])

    return jax.tree_util.tree_map(leaf, *trees)


def _outputs(plant, plan, rows, pp) -> dict:
    """The plant's outputs on the logged samples (``jax.numpy``: traced and differentiable)."""
    from ..core.composite import Composite

    cols = plan.logged_columns
    t = rows[:, cols.index("time [s]")]
    x = jnp.stack([rows[:, cols.index(v.label)] for v in plant.states])
    u = jnp.stack([rows[:, cols.index(v.label)] for v in plant.inputs]) if plant.inputs else \
        jnp.zeros((0,) + t.shape)
    if isinstance(plant, Composite):
        out = plant.named_outputs(t, x, u, pp, jnp)
    else:
        vals = plant.evaluate_outputs(t, x, u, pp, jnp)
        out = {v.label: vals[i] for i, v in enumerate(plant.outputs)}
    return {k: jnp.broadcast_to(a, t.shape) for k, a in out.items()}


def _output_labels(plant, plan) -> tuple[str, ...]:
    """Labels of the outputs :func:`_outputs` gives (found by tracing shapes only)."""
    n = 3
    rows = jax.ShapeDtypeStruct((n, len(plan.columns)), jnp.float64)
    try:
        shapes = jax.eval_shape(lambda r: _outputs(plant, plan, r, plant.params), rows)
    except (AttributeError, NotImplementedError, TypeError):
        return ()
    return tuple(shapes)


def make_groups(cases: dict, free: dict, needed: dict, gradient: Gradient) -> tuple[tuple[Group, ...], Gradient]:
    """Group ``cases`` (label → :class:`Case`) by shared system and scenario; check keys and columns.

    ``needed`` maps each label to the columns the fit reads of it (``{label: [(column, where), ...]}``). Each
    group's plan logs only the columns its residuals read (and, for unlogged outputs, time, states and inputs)
    and is set up for ``gradient`` (:func:`.gradient.configure`); returns the groups and ``gradient`` resolved.
    """
    groups: dict = {}
    for label, case in cases.items():
        system = case.system
        if system.binding is None:
            raise H2loopError(f"system of {type(system.plant).__name__} declares no parameter binding: nothing "
                              "of it can be fitted")
        for key in free:
            if key not in system.binding:
                raise UnknownNameError("fitted number of the built system (free.KEY)", key, system.binding.keys())
            if key in case.fixed:
                raise H2loopError(f"scenario {label!r} sets {key}, which the fit frees: drop it from that "
                                  "scenario's set, or from [free]")
        for key in case.fixed:
            if key not in system.binding:
                raise UnknownNameError(f"number of the built system (scenarios.{label}.set)", key,
                                       system.binding.keys())
        groups.setdefault((id(system), id(case.scenario)), []).append(label)
    plans = {key: make_plan(cases[labels[0]].system.plant, cases[labels[0]].system.controllers,
                            cases[labels[0]].scenario) for key, labels in groups.items()}
    gradient = gradient.resolved(plans.values())
    out = []
    for key, labels in groups.items():
        first = cases[labels[0]]
        # A lone case keeps the engine's packed invariants (its forward-mode gradient of a 120 s bicycle run
        # costs less than on the batch plan and compiles in half the time; bench_fit)
        plan = dataclasses.replace(plans[key], batched=len(labels) > 1)
        wanted = list(dict.fromkeys(c for lab in labels for c, _ in needed.get(lab, ())))
        columns = _read_columns(first.system.plant, plan, wanted, labels, needed)
        kept = tuple(sorted({i for i in columns if i is not None})) or (0,)
        plan = configure(dataclasses.replace(plan, logged=kept), gradient, len(labels), len(free))
        logged = tuple(None if i is None else plan.logged.index(i) for i in columns[:len(wanted)])
        n_rows = plan.n_ticks // plan.log_every + 1
        times = np.arange(n_rows) * plan.tick * plan.log_every
        out.append(Group(tuple(labels), first.system, first.scenario, plan,
                         tuple(cases[lab].fixed for lab in labels), tuple(wanted), times, logged))
    return tuple(out), gradient


def _read_columns(plant, plan, wanted, labels, needed) -> list:
    """The index among ``plan.columns`` of each wanted column (None: an output computed from the logged
    samples), then the columns those outputs read (time, states, inputs)."""
    outputs = None
    index = []
    for c in wanted:
        if c in plan.columns:
            index.append(plan.columns.index(c))
            continue
        outputs = _output_labels(plant, plan) if outputs is None else outputs
        if c not in outputs:
            where = next(w for lab in labels for cc, w in needed.get(lab, ()) if cc == c)
            raise UnknownNameError(f"trajectory column ({where})", c, list(plan.columns[1:]) + list(outputs))
        index.append(None)
    if None in index:
        index += [0] + [plan.columns.index(v.label) for v in (*plant.states, *plant.inputs)]
    return index
